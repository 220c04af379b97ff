//! The motion primitives a planner expands with: the set plus its forward
//! (by first state) and reverse (by last state) lookups.

use std::path::{Path, PathBuf};

use dynoflux_dynamics::{Dynamics, RobotKind};
use dynoflux_primitives::{GeneratorKind, PrimitiveError, PrimitiveIndex, PrimitiveSet};

/// A primitive set with both lookups, bound to its model.
pub struct MotionLibrary<'m> {
    /// The primitives, canonical, in spread order.
    pub set: PrimitiveSet,
    /// Lookup by first state (forward trees).
    pub forward: PrimitiveIndex<'m>,
    /// Lookup by last state (reverse trees).
    pub reverse: PrimitiveIndex<'m>,
}

impl<'m> MotionLibrary<'m> {
    /// Indexes `set` (which must be for `model`) in both directions.
    pub fn new(set: PrimitiveSet, model: &'m dyn Dynamics) -> Result<Self, PrimitiveError> {
        let forward = PrimitiveIndex::forward(&set, model)?;
        let reverse = PrimitiveIndex::reverse(&set, model)?;
        Ok(Self { set, forward, reverse })
    }

    /// Loads a set file for `model`, keeps its first `count` primitives (all
    /// if `None`) and indexes it.
    pub fn load(path: &Path, model: &'m dyn Dynamics, count: Option<usize>) -> Result<Self, PrimitiveError> {
        let mut set = PrimitiveSet::load_for(path, model)?;
        if let Some(n) = count {
            set.truncate(n);
        }
        Self::new(set, model)
    }

    /// The shipped default set of a robot under `root` (the repository's
    /// `primitives/` folder): the random set of the default size.
    pub fn default_path(root: &Path, robot: RobotKind) -> PathBuf {
        dynoflux_primitives::set::set_path(
            root,
            robot,
            GeneratorKind::Random,
            dynoflux_primitives::set::default_count(robot),
        )
    }
}
