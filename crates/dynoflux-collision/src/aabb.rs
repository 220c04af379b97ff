//! Axis-aligned bounding boxes in the world frame (the broad phase's currency).

/// An axis-aligned box `[min, max]` in the world frame \[m\]. An empty box has
/// `min > max` (see [`Aabb::EMPTY`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner `[x, y]` \[m\].
    pub min: [f64; 2],
    /// Upper corner `[x, y]` \[m\].
    pub max: [f64; 2],
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`], overlapping nothing.
    pub const EMPTY: Aabb = Aabb { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] };
    /// The whole plane (for motions with no finite bound, e.g. unbounded linear traffic).
    pub const EVERYTHING: Aabb = Aabb { min: [f64::NEG_INFINITY; 2], max: [f64::INFINITY; 2] };

    /// The box around a disc of radius `r` \[m\] about `c`.
    pub fn around(c: [f64; 2], r: f64) -> Aabb {
        Aabb { min: [c[0] - r, c[1] - r], max: [c[0] + r, c[1] + r] }
    }

    /// The smallest box containing both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: [self.min[0].min(o.min[0]), self.min[1].min(o.min[1])],
            max: [self.max[0].max(o.max[0]), self.max[1].max(o.max[1])],
        }
    }

    /// The box grown by `margin` \[m\] on every side.
    pub fn inflated(self, margin: f64) -> Aabb {
        Aabb { min: [self.min[0] - margin, self.min[1] - margin], max: [self.max[0] + margin, self.max[1] + margin] }
    }

    /// The box moved by `d` \[m\].
    pub fn translated(self, d: [f64; 2]) -> Aabb {
        Aabb { min: [self.min[0] + d[0], self.min[1] + d[1]], max: [self.max[0] + d[0], self.max[1] + d[1]] }
    }

    /// True when the closed boxes share a point (false if either is empty).
    #[inline]
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min[0] <= o.max[0] && o.min[0] <= self.max[0] && self.min[1] <= o.max[1] && o.min[1] <= self.max[1]
    }

    /// True when the box has no point (`min > max` on some axis, or NaN).
    pub fn is_empty(&self) -> bool {
        !(self.min[0] <= self.max[0] && self.min[1] <= self.max[1])
    }

    /// The centre `[x, y]` \[m\].
    pub fn center(&self) -> [f64; 2] {
        [0.5 * (self.min[0] + self.max[0]), 0.5 * (self.min[1] + self.max[1])]
    }
}
