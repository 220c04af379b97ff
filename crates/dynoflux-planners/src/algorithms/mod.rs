//! The planners: one file each, built from the toolbox.

pub(crate) mod kist;
pub(crate) mod naive_db_rrt;
pub(crate) mod st_db_rrt;
pub(crate) mod st_gbrrt;

use crate::toolbox::tree::SpaceTimeTree;

/// The two trees of a finished run, for inspection in tests.
#[cfg_attr(not(test), expect(dead_code, reason = "only the unit tests read the trees"))]
pub(crate) struct GrownTrees {
    /// The feasible forward tree from the start (every edge `Edge::Rollout`).
    pub(crate) forward: SpaceTimeTree,
    /// The reverse tree of discontinuity-bounded primitives from goal roots.
    pub(crate) reverse: SpaceTimeTree,
}

#[cfg(test)]
mod tests;
