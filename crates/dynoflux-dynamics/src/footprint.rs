//! The robot's collision footprint: plain boxes with poses, in the world frame.
//!
//! This crate does not know about obstacles; `dynoflux-collision` turns these
//! parts into shapes. Each part also carries the Jacobian of its pose with
//! respect to the state, so that the collision crate can chain the gradient of
//! a signed distance (with respect to the part's pose) into a gradient with
//! respect to the state without knowing the model.

/// Largest state dimension of the shipped models (the planar rotor has 6).
pub const MAX_NX: usize = 6;

/// One rigid box of the footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxPart {
    /// Full side lengths [m]: `size[0]` along the part's own x-axis (the
    /// heading), `size[1]` across it.
    pub size: [f64; 2],
    /// Pose of the box centre in the world frame: `[x [m], y [m], angle [rad]]`.
    pub pose: [f64; 3],
    /// `pose_jacobian[r][j]` = d pose[r] / d state[j] (only the first `nx`
    /// columns are meaningful; the rest are zero).
    pub pose_jacobian: [[f64; MAX_NX]; 3],
}

/// The footprint at one state: one box (unicycles, rotor) or two (car and
/// trailer). The robot is free only if every part is free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    parts: [BoxPart; 2],
    len: usize,
}

impl Footprint {
    /// A footprint of one box.
    pub fn one(part: BoxPart) -> Self {
        Self { parts: [part, part], len: 1 }
    }

    /// A footprint of two boxes.
    pub fn two(a: BoxPart, b: BoxPart) -> Self {
        Self { parts: [a, b], len: 2 }
    }

    /// The parts, in the model's order (the car first, then the trailer).
    pub fn parts(&self) -> &[BoxPart] {
        &self.parts[..self.len]
    }

    /// Radius [m] of a disc about the reference point that contains every part
    /// (for conservative broad phases).
    pub fn bounding_radius_about(&self, x: f64, y: f64) -> f64 {
        self.parts()
            .iter()
            .map(|p| {
                let half_diag = 0.5 * (p.size[0].hypot(p.size[1]));
                (p.pose[0] - x).hypot(p.pose[1] - y) + half_diag
            })
            .fold(0.0, f64::max)
    }
}

/// A box centred at the state's `(x, y)` (indices 0 and 1) turned by the state's
/// angle at `angle_index`.
pub(crate) fn centred_box(size: [f64; 2], x: &[f64], angle_index: usize) -> BoxPart {
    let mut jac = [[0.0; MAX_NX]; 3];
    jac[0][0] = 1.0;
    jac[1][1] = 1.0;
    jac[2][angle_index] = 1.0;
    BoxPart { size, pose: [x[0], x[1], x[angle_index]], pose_jacobian: jac }
}
