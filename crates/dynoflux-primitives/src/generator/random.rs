//! The random generator: piecewise-constant controls with random durations.
//!
//! One draw: a canonical start (with probability `p_rest_start` at rest: the
//! `rest_components` set to 0), a total length uniform in
//! `min_steps..=max_steps`, split at random cut points into 1 to
//! `max_segments` segments. Each segment holds one control, drawn as:
//! - wait (`p_wait`): the model's neutral control (zero; hover for the rotor);
//! - slow (`p_slow`): neutral plus a fraction in `[0, slow_scale]` of a
//!   uniform control's deviation from neutral;
//! - partial (`p_partial`): uniform, with one random component set to neutral
//!   (turning in place, driving straight, a pure thrust change);
//! - extreme (`p_extreme`): every component at its lower or upper bound;
//! - otherwise uniform in the control box.
//!
//! The segment is rolled out with the model's `step`; if a state leaves the
//! bounds (the car's hitch limit included), the control's deviation from
//! neutral is halved (up to `max_shrinks` times, then neutral is tried); if
//! even that fails the draw starts over (up to `max_attempts`). Every kept
//! primitive is therefore a feasible rollout, and waiting, slow and
//! time-suboptimal motions all have positive probability.

use dynoflux_dynamics::random::{index, uniform, unit};
use dynoflux_dynamics::{Dynamics, RobotKind};
use rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::error::PrimitiveError;
use crate::generator::{Generator, canonical_start, draw_rng};
use crate::primitive::Primitive;
use crate::set::{Origin, PrimitiveSet};

/// Parameters of the random generator (recorded in the file header).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomParams {
    /// Shortest primitive, in steps.
    pub min_steps: u32,
    /// Longest primitive, in steps.
    pub max_steps: u32,
    /// Most constant-control segments per primitive (at least 1).
    pub max_segments: u32,
    /// Probability of a waiting (neutral) segment.
    pub p_wait: f64,
    /// Probability of a slow segment.
    pub p_slow: f64,
    /// Largest fraction of a uniform control's deviation from neutral in a slow segment.
    pub slow_scale: f64,
    /// Probability of a segment with one component neutral.
    pub p_partial: f64,
    /// Probability of a bang-bang segment (every component at a bound).
    pub p_extreme: f64,
    /// Probability that the start is at rest.
    pub p_rest_start: f64,
    /// State components set to 0 in a rest start (velocities; the rotor also
    /// levels `theta` so that hovering is a true wait).
    pub rest_components: Vec<usize>,
    /// Attempts per draw before giving up.
    pub max_attempts: u32,
    /// Halvings of an infeasible segment's control before trying neutral.
    pub max_shrinks: u32,
}

impl RandomParams {
    /// The defaults of the shipped sets. Unicycles and car: 5 to 20 steps
    /// (0.5 to 2 s at dt = 0.1), up to 3 segments. Planar rotor: 10 to 50
    /// steps (0.1 to 0.5 s at dt = 0.01), up to 4 segments. Rest starts:
    /// second-order unicycle (v = omega = 0) and rotor (theta = omega = 0),
    /// probability 0.2; the first-order models are always "at rest".
    pub fn for_robot(robot: RobotKind) -> Self {
        let base = Self {
            min_steps: 5,
            max_steps: 20,
            max_segments: 3,
            p_wait: 0.1,
            p_slow: 0.15,
            slow_scale: 0.3,
            p_partial: 0.2,
            p_extreme: 0.15,
            p_rest_start: 0.0,
            rest_components: Vec::new(),
            max_attempts: 1000,
            max_shrinks: 6,
        };
        match robot {
            RobotKind::Unicycle1 | RobotKind::CarWithTrailer => base,
            RobotKind::Unicycle2 => Self { p_rest_start: 0.2, rest_components: vec![3, 4], ..base },
            RobotKind::PlanarRotor => Self {
                min_steps: 10,
                max_steps: 50,
                max_segments: 4,
                p_rest_start: 0.2,
                rest_components: vec![2, 5],
                max_shrinks: 8,
                ..base
            },
        }
    }

    /// Checks the parameters against `model`.
    pub fn check(&self, model: &dyn Dynamics) -> Result<(), PrimitiveError> {
        let bad = |s: String| Err(PrimitiveError::BadParameters(s));
        if self.min_steps == 0 || self.min_steps > self.max_steps {
            return bad(format!("need 1 <= min_steps <= max_steps, got {} and {}", self.min_steps, self.max_steps));
        }
        if self.max_segments == 0 || self.max_attempts == 0 {
            return bad("max_segments and max_attempts must be at least 1".into());
        }
        let ps = [self.p_wait, self.p_slow, self.p_partial, self.p_extreme, self.p_rest_start, self.slow_scale];
        if ps.iter().any(|p| !(0.0..=1.0).contains(p))
            || self.p_wait + self.p_slow + self.p_partial + self.p_extreme > 1.0
        {
            return bad("probabilities and slow_scale must lie in [0, 1], the segment probabilities sum to <= 1".into());
        }
        if let Some(&j) = self.rest_components.iter().find(|&&j| j >= model.nx()) {
            return bad(format!("rest component {j} out of range for nx = {}", model.nx()));
        }
        Ok(())
    }
}

/// Generates draw `draw` of the random generator under master seed `seed`.
/// Deterministic in `(model, params, seed, draw)`.
pub fn random_primitive(
    model: &dyn Dynamics,
    params: &RandomParams,
    seed: u64,
    draw: u32,
) -> Result<Primitive, PrimitiveError> {
    params.check(model)?;
    let mut rng = draw_rng(seed, draw);
    for _ in 0..params.max_attempts {
        if let Some(p) = attempt(model, params, &mut rng) {
            return Ok(p);
        }
    }
    Err(PrimitiveError::GenerationFailed { draw, attempts: params.max_attempts })
}

/// Generates a whole random set on the calling thread: draws `0..count`, then
/// spread ordering. `cargo xtask gen-primitives` computes the same draws in
/// parallel and gives the same file.
pub fn generate_random_set(
    model: &dyn Dynamics,
    params: &RandomParams,
    seed: u64,
    count: usize,
) -> Result<PrimitiveSet, PrimitiveError> {
    let drawn = (0..count as u32)
        .map(|d| random_primitive(model, params, seed, d).map(|p| (Origin { draw: d, piece: 0 }, p)))
        .collect::<Result<Vec<_>, _>>()?;
    PrimitiveSet::assemble(model, Generator::Random(params.clone()), seed, drawn)
}

/// One attempt of a draw; `None` when a segment cannot be made feasible.
fn attempt(model: &dyn Dynamics, params: &RandomParams, rng: &mut dyn Rng) -> Option<Primitive> {
    let (nx, nu) = (model.nx(), model.nu());
    let mut x0 = vec![0.0; nx];
    canonical_start(model, rng, &mut x0);
    if unit(rng) < params.p_rest_start {
        for &j in &params.rest_components {
            x0[j] = 0.0;
        }
    }
    if model.state_violation(&x0) > 0.0 {
        return None;
    }
    let n = params.min_steps as usize + index(rng, (params.max_steps - params.min_steps + 1) as usize);
    let segments = segment_lengths(rng, n, params.max_segments as usize);

    let mut states = Vec::with_capacity((n + 1) * nx);
    let mut controls = Vec::with_capacity(n * nu);
    states.extend_from_slice(&x0);
    let mut u = vec![0.0; nu];
    for len in segments {
        draw_control(model, params, rng, &mut u);
        if !roll_segment(model, params, &mut u, len, &mut states, &mut controls) {
            return None;
        }
    }
    Primitive::new(nx, nu, states, controls).ok()
}

/// Splits `n` steps into `1..=max_segments` positive lengths at random cut points.
fn segment_lengths(rng: &mut dyn Rng, n: usize, max_segments: usize) -> Vec<usize> {
    let k = 1 + index(rng, max_segments.min(n));
    // Choose k - 1 distinct cuts in 1..n by a partial Fisher-Yates shuffle.
    let mut cuts: Vec<usize> = (1..n).collect();
    for i in 0..k - 1 {
        let j = i + index(rng, cuts.len() - i);
        cuts.swap(i, j);
    }
    let mut cuts: Vec<usize> = cuts[..k - 1].to_vec();
    cuts.sort_unstable();
    let mut lengths = Vec::with_capacity(k);
    let mut prev = 0;
    for c in cuts.into_iter().chain(std::iter::once(n)) {
        lengths.push(c - prev);
        prev = c;
    }
    lengths
}

/// Draws one segment control into `u` (see the module docs for the modes).
fn draw_control(model: &dyn Dynamics, params: &RandomParams, rng: &mut dyn Rng, u: &mut [f64]) {
    let (lo, hi, neutral) = (model.control_lower(), model.control_upper(), model.neutral_control());
    let r = unit(rng);
    let uniform_box = |u: &mut [f64], rng: &mut dyn Rng| {
        for i in 0..u.len() {
            u[i] = uniform(rng, lo[i], hi[i]);
        }
    };
    let (w, s, p, e) = (params.p_wait, params.p_slow, params.p_partial, params.p_extreme);
    if r < w {
        u.copy_from_slice(neutral);
    } else if r < w + s {
        let scale = uniform(rng, 0.0, params.slow_scale);
        uniform_box(u, rng);
        for i in 0..u.len() {
            u[i] = neutral[i] + scale * (u[i] - neutral[i]);
        }
    } else if r < w + s + p {
        uniform_box(u, rng);
        let i = index(rng, u.len());
        u[i] = neutral[i];
    } else if r < w + s + p + e {
        for i in 0..u.len() {
            u[i] = if unit(rng) < 0.5 { lo[i] } else { hi[i] };
        }
    } else {
        uniform_box(u, rng);
    }
    model.clamp_control(u);
}

/// Appends `len` steps with control `u` from the last state, shrinking `u`
/// toward neutral while a state leaves the bounds. Returns false when even
/// the neutral control is infeasible (nothing is appended then).
fn roll_segment(
    model: &dyn Dynamics,
    params: &RandomParams,
    u: &mut [f64],
    len: usize,
    states: &mut Vec<f64>,
    controls: &mut Vec<f64>,
) -> bool {
    let nx = model.nx();
    let neutral = model.neutral_control();
    let start = states.len();
    for shrink in 0..=params.max_shrinks + 1 {
        if shrink == params.max_shrinks + 1 {
            u.copy_from_slice(neutral);
        } else if shrink > 0 {
            for i in 0..u.len() {
                u[i] = neutral[i] + 0.5 * (u[i] - neutral[i]);
            }
            model.clamp_control(u);
        }
        states.truncate(start);
        let mut ok = true;
        for _ in 0..len {
            let at = states.len() - nx;
            states.extend_from_within(at..);
            let (prev, next) = states.split_at_mut(at + nx);
            model.step(&prev[at..], u, next);
            if model.state_violation(next) > 0.0 {
                ok = false;
                break;
            }
        }
        if ok {
            for _ in 0..len {
                controls.extend_from_slice(u);
            }
            return true;
        }
    }
    states.truncate(start);
    false
}
