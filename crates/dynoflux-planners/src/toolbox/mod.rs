//! The space-time toolbox the planners are built from (crate-internal).
//!
//! - `tree`: space-time trees on the model's time grid, node ids, the
//!   pseudometric and time-consistent nearest neighbours;
//! - `sampler`: conditional space-time sampling in a time window that grows
//!   batch by batch (ST-RRT*'s progressive goal-region expansion);
//! - `expand`: Expand and Connect with delta-discontinuity-bounded
//!   primitives (RAND, BEST);
//! - `bidirectional`: the Db-RRT round over a start and a goal tree (Expand
//!   one, Connect the other, report where they meet);
//! - `rollout`: feasible forward growth (PROP, random action rollouts) and
//!   the piece check that makes a rollout an exact tree edge;
//! - `repair`: from two tree branches to a DDP-repaired trajectory, and
//!   time-scaling of a solution.

pub(crate) mod bidirectional;
pub(crate) mod expand;
pub(crate) mod repair;
pub(crate) mod rollout;
pub(crate) mod sampler;
pub(crate) mod tree;
