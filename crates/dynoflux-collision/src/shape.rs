//! Obstacle shapes in their own frame, and their validation.
//!
//! A shape is described in its own frame (x along the shape's angle, y across);
//! a pose `[x \[m\], y \[m\], angle \[rad\]]` places that frame in the world. A box is
//! centred on the frame origin, a circle too; a polygon's vertices are given in
//! the frame (the origin need not be inside it).

use std::f64::consts::PI;

/// Sine of the smallest turn accepted between consecutive polygon edges: turns
/// below it count as collinear (a degenerate polygon).
const MIN_TURN_SINE: f64 = 1e-9;

/// Number of points `vertices_at` uses to draw a circle.
pub const CIRCLE_DRAW_POINTS: usize = 32;

/// An obstacle shape in its own frame (metres).
///
/// Build it with [`Shape::new_box`], [`Shape::circle`] or [`Shape::polygon`]
/// (they validate); a shape written as a literal is validated again by
/// `Obstacle::new`.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A rectangle centred on the frame origin; `size` = full side lengths \[m\]
    /// along the frame's x and y axes.
    Box {
        /// Full side lengths `[sx, sy]` \[m\], both positive.
        size: [f64; 2],
    },
    /// A disc centred on the frame origin.
    Circle {
        /// Radius \[m\], positive.
        radius: f64,
    },
    /// A strictly convex polygon, vertices counter-clockwise in the shape frame \[m\].
    Polygon {
        /// At least 3 vertices `[x, y]` \[m\], counter-clockwise, strictly convex.
        vertices: Vec<[f64; 2]>,
    },
}

/// What is wrong with a shape. Messages name the scenario-file key (`size`,
/// `radius`, `vertices`) and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A box side length is zero, negative or not finite.
    #[error("size must be positive and finite: size[{index}] = {value}")]
    BadSize {
        /// Which side (0 = x, 1 = y).
        index: usize,
        /// The offending value \[m\].
        value: f64,
    },
    /// The circle radius is zero, negative or not finite.
    #[error("radius must be positive and finite: radius = {value}")]
    BadRadius {
        /// The offending value \[m\].
        value: f64,
    },
    /// Fewer than 3 polygon vertices.
    #[error("vertices must have at least 3 points, got {count}")]
    TooFewVertices {
        /// How many were given.
        count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertices must be finite: vertices[{index}][{coord}] = {value}")]
    NonFiniteVertex {
        /// The vertex index.
        index: usize,
        /// The coordinate (0 = x, 1 = y).
        coord: usize,
        /// The offending value.
        value: f64,
    },
    /// Every turn is clockwise: the polygon is convex but given clockwise.
    #[error("vertices must be counter-clockwise: the polygon is clockwise (reverse the order)")]
    Clockwise,
    /// Turns of both signs: the polygon is not convex.
    #[error("vertices must form a convex polygon: the turn at vertices[{index}] goes the other way")]
    NotConvex {
        /// The first vertex whose turn disagrees with the polygon's orientation.
        index: usize,
    },
    /// A vertex repeats its predecessor or lies on the line through its neighbours.
    #[error(
        "vertices must be strictly convex: vertices[{index}] repeats a neighbour or is collinear with its neighbours"
    )]
    Degenerate {
        /// The offending vertex.
        index: usize,
    },
    /// All turns go left but the boundary goes round more than once (a star).
    #[error("vertices must form a simple polygon: the boundary winds {turns} times around")]
    SelfIntersecting {
        /// How many times the boundary winds around.
        turns: usize,
    },
}

impl Shape {
    /// A box with full side lengths `size` \[m\]; both must be positive and finite.
    ///
    /// ```
    /// use dynoflux_collision::Shape;
    /// assert!(Shape::new_box([1.0, 0.5]).is_ok());
    /// assert_eq!(
    ///     Shape::new_box([1.0, 0.0]).unwrap_err().to_string(),
    ///     "size must be positive and finite: size[1] = 0"
    /// );
    /// ```
    pub fn new_box(size: [f64; 2]) -> Result<Shape, ShapeError> {
        let shape = Shape::Box { size };
        shape.validate()?;
        Ok(shape)
    }

    /// A circle of radius `radius` \[m\] (positive, finite).
    pub fn circle(radius: f64) -> Result<Shape, ShapeError> {
        let shape = Shape::Circle { radius };
        shape.validate()?;
        Ok(shape)
    }

    /// A convex polygon from at least 3 counter-clockwise vertices \[m\] in the
    /// shape frame. Rejected: non-finite coordinates, clockwise order, a
    /// non-convex or self-intersecting outline, repeated or collinear vertices
    /// (every turn must have a sine above 1e-9).
    pub fn polygon(vertices: Vec<[f64; 2]>) -> Result<Shape, ShapeError> {
        let shape = Shape::Polygon { vertices };
        shape.validate()?;
        Ok(shape)
    }

    /// Checks the invariants the constructors promise (for shapes written as literals).
    pub fn validate(&self) -> Result<(), ShapeError> {
        match self {
            Shape::Box { size } => {
                for (index, &value) in size.iter().enumerate() {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(ShapeError::BadSize { index, value });
                    }
                }
                Ok(())
            }
            Shape::Circle { radius } => {
                if radius.is_finite() && *radius > 0.0 {
                    Ok(())
                } else {
                    Err(ShapeError::BadRadius { value: *radius })
                }
            }
            Shape::Polygon { vertices } => validate_polygon(vertices),
        }
    }

    /// Radius \[m\] of the smallest disc about the shape frame's origin that
    /// contains the shape (for a box: half its diagonal).
    pub fn bounding_radius(&self) -> f64 {
        match self {
            Shape::Box { size } => 0.5 * size[0].hypot(size[1]),
            Shape::Circle { radius } => *radius,
            Shape::Polygon { vertices } => vertices.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max),
        }
    }

    /// The outline in the world frame at `pose = [x, y, angle]` [m, m, rad],
    /// counter-clockwise, for drawing. A circle is sampled with
    /// [`CIRCLE_DRAW_POINTS`] points on its boundary (an inscribed polygon).
    pub fn vertices_at(&self, pose: [f64; 3]) -> Vec<[f64; 2]> {
        let (s, c) = pose[2].sin_cos();
        let place = |v: [f64; 2]| [pose[0] + c * v[0] - s * v[1], pose[1] + s * v[0] + c * v[1]];
        match self {
            Shape::Box { size } => {
                let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
                [[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]].into_iter().map(place).collect()
            }
            Shape::Circle { radius } => (0..CIRCLE_DRAW_POINTS)
                .map(|i| {
                    let a = 2.0 * PI * i as f64 / CIRCLE_DRAW_POINTS as f64;
                    place([radius * a.cos(), radius * a.sin()])
                })
                .collect(),
            Shape::Polygon { vertices } => vertices.iter().copied().map(place).collect(),
        }
    }
}

fn validate_polygon(vertices: &[[f64; 2]]) -> Result<(), ShapeError> {
    let n = vertices.len();
    if n < 3 {
        return Err(ShapeError::TooFewVertices { count: n });
    }
    for (index, v) in vertices.iter().enumerate() {
        for (coord, &value) in v.iter().enumerate() {
            if !value.is_finite() {
                return Err(ShapeError::NonFiniteVertex { index, coord, value });
            }
        }
    }
    // The turn at vertex i is between edge (i-1 -> i) and edge (i -> i+1).
    let mut turn_sign = Vec::with_capacity(n);
    let mut total_turn = 0.0;
    for i in 0..n {
        let a = vertices[(i + n - 1) % n];
        let b = vertices[i];
        let c = vertices[(i + 1) % n];
        let e1 = [b[0] - a[0], b[1] - a[1]];
        let e2 = [c[0] - b[0], c[1] - b[1]];
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        let dot = e1[0] * e2[0] + e1[1] * e2[1];
        let scale = e1[0].hypot(e1[1]) * e2[0].hypot(e2[1]);
        // False also for a zero-length edge (scale = 0), an exact reversal, and
        // NaN from coordinates so large that the products overflow.
        let turns = cross.abs() > MIN_TURN_SINE * scale;
        if !turns {
            return Err(ShapeError::Degenerate { index: i });
        }
        turn_sign.push(cross > 0.0);
        total_turn += cross.atan2(dot);
    }
    if turn_sign.iter().all(|&left| !left) {
        return Err(ShapeError::Clockwise);
    }
    if let Some(index) = turn_sign.iter().position(|&left| !left) {
        return Err(ShapeError::NotConvex { index });
    }
    // All turns are left; a simple convex polygon turns exactly once (2 pi).
    let turns = (total_turn / (2.0 * PI)).round() as usize;
    if turns != 1 {
        return Err(ShapeError::SelfIntersecting { turns });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_and_circle_reject_bad_sizes() {
        assert!(matches!(Shape::new_box([0.0, 1.0]), Err(ShapeError::BadSize { index: 0, .. })));
        assert!(matches!(Shape::new_box([1.0, -1.0]), Err(ShapeError::BadSize { index: 1, .. })));
        assert!(matches!(Shape::new_box([f64::NAN, 1.0]), Err(ShapeError::BadSize { index: 0, .. })));
        assert!(matches!(Shape::new_box([f64::INFINITY, 1.0]), Err(ShapeError::BadSize { .. })));
        assert!(matches!(Shape::circle(0.0), Err(ShapeError::BadRadius { .. })));
        assert!(matches!(Shape::circle(f64::NAN), Err(ShapeError::BadRadius { .. })));
        assert_eq!(Shape::circle(-1.0).unwrap_err().to_string(), "radius must be positive and finite: radius = -1");
        assert!(Shape::circle(0.3).is_ok());
    }

    #[test]
    fn polygon_validation() {
        let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(Shape::polygon(square.clone()).is_ok());
        let mut cw = square.clone();
        cw.reverse();
        assert_eq!(Shape::polygon(cw), Err(ShapeError::Clockwise));
        assert_eq!(Shape::polygon(vec![[0.0, 0.0], [1.0, 0.0]]), Err(ShapeError::TooFewVertices { count: 2 }));
        // A dent at vertex 2.
        let dent = vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]];
        assert_eq!(Shape::polygon(dent), Err(ShapeError::NotConvex { index: 2 }));
        // Vertex 1 on the edge from 0 to 2.
        let collinear = vec![[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(Shape::polygon(collinear), Err(ShapeError::Degenerate { index: 1 }));
        let repeated = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(matches!(Shape::polygon(repeated), Err(ShapeError::Degenerate { .. })));
        let all_collinear = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(matches!(Shape::polygon(all_collinear), Err(ShapeError::Degenerate { .. })));
        // A pentagram: five left turns that wind twice.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|i| {
                let a = 2.0 * PI * (2 * i) as f64 / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert_eq!(Shape::polygon(star), Err(ShapeError::SelfIntersecting { turns: 2 }));
        let nan = vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]];
        assert_eq!(Shape::polygon(nan).unwrap_err().to_string(), "vertices must be finite: vertices[1][1] = NaN");
    }

    #[test]
    fn bounding_radius_and_outline() {
        let b = Shape::new_box([2.0, 1.0]).unwrap();
        assert!((b.bounding_radius() - 1.25f64.sqrt()).abs() < 1e-15);
        let outline = b.vertices_at([1.0, 2.0, PI / 2.0]);
        // The corner (hx, -hy) = (1, -0.5) turned by 90 degrees is (0.5, 1).
        assert!((outline[0][0] - 1.5).abs() < 1e-12 && (outline[0][1] - 3.0).abs() < 1e-12);
        let c = Shape::circle(0.5).unwrap();
        assert_eq!(c.vertices_at([0.0; 3]).len(), CIRCLE_DRAW_POINTS);
        let tri = Shape::polygon(vec![[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]]).unwrap();
        assert_eq!(tri.bounding_radius(), 4.0);
    }
}
