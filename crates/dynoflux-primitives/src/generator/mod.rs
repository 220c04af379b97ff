//! Primitive generators and their seeding.
//!
//! Reproducibility: draw `i` of a set with master seed `s` uses
//! [`draw_rng`]`(s, i)`, a ChaCha8 generator seeded with `s` on stream `i`.
//! Draws are independent of each other, so computing them on any number of
//! threads gives the same primitives; [`PrimitiveSet::assemble`] then orders
//! them by spread.
//!
//! [`PrimitiveSet::assemble`]: crate::PrimitiveSet::assemble

pub mod random;
pub mod time_optimal;

use dynoflux_dynamics::Dynamics;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::set::GeneratorKind;

pub use random::{RandomParams, generate_random_set, random_primitive};
pub use time_optimal::{TimeOptimalDraw, TimeOptimalParams, generate_time_optimal_set, time_optimal_draw};

/// The generator of a set with all its parameters, as recorded in the header
/// (JSON: `{"kind": "random", "params": {...}}`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "params", rename_all = "kebab-case")]
pub enum Generator {
    /// Random piecewise-constant controls.
    Random(RandomParams),
    /// Pieces of time-optimal trajectories.
    TimeOptimal(TimeOptimalParams),
}

impl Generator {
    /// Which of the generator kinds this is.
    pub fn kind(&self) -> GeneratorKind {
        match self {
            Self::Random(_) => GeneratorKind::Random,
            Self::TimeOptimal(_) => GeneratorKind::TimeOptimal,
        }
    }
}

/// The random generator of draw `draw` under master seed `seed`: ChaCha8
/// seeded with `seed_from_u64(seed)`, on stream `draw`.
pub fn draw_rng(seed: u64, draw: u32) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::from(draw));
    rng
}

/// Draws a canonical start: `Dynamics::sample_state` with the position box
/// `[0, 0]^2`, then `Dynamics::canonicalize` (the rotor's linear velocity
/// becomes 0). Angles are uniform, velocities uniform in their bounds, the
/// car's trailer within the hitch limit.
pub fn canonical_start(model: &dyn Dynamics, rng: &mut dyn Rng, out: &mut [f64]) {
    model.sample_state(rng, [0.0, 0.0], [0.0, 0.0], out);
    model.canonicalize(out);
}
