//! Point queries against parry (an independent implementation) and the speed
//! bound against finite differences of sampled motions.

mod common;

use common::{random_motion, random_pose, random_shape};
use dynoflux_collision::{Motion, Obstacle, Shape};
use dynoflux_dynamics::random::uniform;
use parry2d_f64::na::{Isometry2, Point2, Vector2};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// Parry's signed distance from `p` to `shape` placed at `pose`.
fn parry_signed_distance(shape: &Shape, pose: [f64; 3], p: [f64; 2]) -> f64 {
    let iso = Isometry2::new(Vector2::new(pose[0], pose[1]), pose[2]);
    let q = Point2::new(p[0], p[1]);
    let proj = match shape {
        Shape::Box { size } => Cuboid::new(Vector2::new(size[0] / 2.0, size[1] / 2.0)).project_point(&iso, &q, false),
        Shape::Circle { radius } => Ball::new(*radius).project_point(&iso, &q, false),
        Shape::Polygon { vertices } => {
            let pts: Vec<_> = vertices.iter().map(|v| Point2::new(v[0], v[1])).collect();
            ConvexPolygon::from_convex_polyline(pts).unwrap().project_point(&iso, &q, false)
        }
    };
    let d = (proj.point - q).norm();
    if proj.is_inside { -d } else { d }
}

#[test]
fn point_signed_distance_matches_parry_for_every_shape_kind() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let (mut inside, mut outside) = (0, 0);
    for case in 0..6000 {
        let shape = random_shape(&mut rng);
        let pose = random_pose(&mut rng, [-1.0, -1.0], [1.0, 1.0]);
        let o = Obstacle::new(shape.clone(), Motion::Static { pose }).unwrap();
        let p = [pose[0] + uniform(&mut rng, -1.5, 1.5), pose[1] + uniform(&mut rng, -1.5, 1.5)];
        let ours = o.point_signed_distance(p, 0.0);
        let reference = parry_signed_distance(&shape, pose, p);
        assert!(
            (ours - reference).abs() < 1e-9,
            "case {case}: {shape:?} at {pose:?}, p = {p:?}: {ours} vs {reference}"
        );
        if ours < 0.0 { inside += 1 } else { outside += 1 }
    }
    // Both branches were exercised many times.
    assert!(inside > 500 && outside > 500, "inside {inside}, outside {outside}");
}

#[test]
fn point_signed_distance_follows_the_motion() {
    let bar = Obstacle::new(
        Shape::new_box([1.0, 0.2]).unwrap(),
        Motion::Rotate { pose: [0.0, 0.0, 0.0], pivot: [0.0, 0.0], omega: 1.0 },
    )
    .unwrap();
    // The bar's tip region: outside at t = 0, inside after a quarter turn.
    assert!((bar.point_signed_distance([0.0, 0.4], 0.0) - 0.3).abs() < 1e-12);
    assert!((bar.point_signed_distance([0.0, 0.4], std::f64::consts::FRAC_PI_2) + 0.1).abs() < 1e-12);
}

#[test]
fn no_point_of_a_moving_obstacle_is_faster_than_its_speed_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for kind in 0..5 {
        for _ in 0..200 {
            let shape = random_shape(&mut rng);
            let o = Obstacle::new(shape.clone(), random_motion(&mut rng, kind, [-2.0, -2.0], [2.0, 2.0])).unwrap();
            let bound = o.max_point_speed();
            if !bound.is_finite() {
                // Only a loop that jumps back has no finite bound.
                assert!(matches!(o.motion(), Motion::Waypoints { .. }));
                continue;
            }
            let h = 1e-4;
            for _ in 0..20 {
                let t = uniform(&mut rng, 0.0, 20.0);
                let (a, b) = (shape.vertices_at(o.pose_at(t)), shape.vertices_at(o.pose_at(t + h)));
                for (va, vb) in a.iter().zip(&b) {
                    let speed = (vb[0] - va[0]).hypot(vb[1] - va[1]) / h;
                    // A waypoint corner inside [t, t + h] may be crossed; the
                    // average speed over the step still cannot exceed the bound.
                    assert!(speed <= bound * (1.0 + 1e-6) + 1e-9, "{:?}: speed {speed} > bound {bound}", o.motion());
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 10_000, "checked {checked}");
    let still = Obstacle::new(Shape::circle(1.0).unwrap(), Motion::Static { pose: [0.0; 3] }).unwrap();
    assert_eq!(still.max_point_speed(), 0.0);
}
