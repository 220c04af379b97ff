//! The narrow phase against the independent reference in `common` (and, more
//! loosely, against parry) on thousands of random seeded configurations.

mod common;

use common::{Placed, part_polygon, placed_obstacle, point_segment, random_part, random_polygon, random_pose};
use dynoflux_collision::{Motion, Obstacle, Shape, World};
use dynoflux_dynamics::Footprint;
use dynoflux_dynamics::random::uniform;
use parry2d_f64::na::{Isometry2, Point2, Vector2};
use parry2d_f64::shape::{Ball, ConvexPolygon, Cuboid, Shape as ParryShape};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const CASES: usize = 4000;

fn single_world(shape: Shape, pose: [f64; 3]) -> World {
    let o = Obstacle::new(shape, Motion::Static { pose }).unwrap();
    World::new([-10.0, -10.0], [10.0, 10.0], vec![o]).unwrap()
}

fn boundary_distance(p: [f64; 2], placed: &Placed) -> f64 {
    match placed {
        Placed::Poly(v) => {
            (0..v.len()).map(|i| point_segment(p, v[i], v[(i + 1) % v.len()])).fold(f64::INFINITY, f64::min)
        }
        Placed::Disc(c, r) => ((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs(),
    }
}

/// Checks one shape kind against the reference; returns (overlapping, separated) counts.
fn check_kind(seed: u64, spread: f64, make: impl Fn(&mut ChaCha8Rng) -> Shape) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut hits, mut misses) = (0, 0);
    for case in 0..CASES {
        let shape = make(&mut rng);
        let pose = random_pose(&mut rng, [-1.0, -1.0], [1.0, 1.0]);
        let world = single_world(shape, pose);
        let part = random_part(&mut rng, [0.0, 0.0], spread);
        let fp = Footprint::one(part);
        let robot = part_polygon(&part);
        let placed = placed_obstacle(&world.obstacles()[0], 0.0);

        let expected_hit = common::overlaps(&robot, &placed);
        let expected_d = common::signed_distance(&robot, &placed);
        assert_eq!(world.footprint_free(&fp, 0.0), !expected_hit, "case {case}: boolean, reference d = {expected_d}");
        let prox = world.footprint_signed_distance(&fp, 0.0, f64::INFINITY);
        assert!(
            (prox.distance - expected_d).abs() <= 1e-9,
            "case {case}: distance {} vs reference {expected_d}",
            prox.distance
        );
        assert_eq!(prox.obstacle, Some(0));
        let pen = world.footprint_penetration(&fp, 0.0);
        assert!(
            (pen - (-expected_d).max(0.0)).abs() <= 1e-9,
            "case {case}: penetration {pen} vs reference {expected_d}"
        );

        // The witness lies on the robot's boundary and witness + d * normal on the obstacle's.
        let w = prox.witness;
        let n = prox.normal;
        assert!((n[0].hypot(n[1]) - 1.0).abs() < 1e-12);
        assert!(boundary_distance(w, &Placed::Poly(robot.clone())) < 1e-9, "case {case}: witness off the robot");
        let on_obstacle = [w[0] + prox.distance * n[0], w[1] + prox.distance * n[1]];
        assert!(boundary_distance(on_obstacle, &placed) < 1e-9, "case {case}: matching point off the obstacle");

        // A cutoff below the distance hides the obstacle; above it changes nothing.
        let hidden = world.footprint_signed_distance(&fp, 0.0, expected_d - 0.05);
        assert_eq!((hidden.distance, hidden.obstacle), (expected_d - 0.05, None));
        let shown = world.footprint_signed_distance(&fp, 0.0, expected_d + 0.05);
        assert!((shown.distance - expected_d).abs() <= 1e-9 && shown.obstacle == Some(0));

        if expected_hit { hits += 1 } else { misses += 1 }
    }
    (hits, misses)
}

fn assert_mixed((hits, misses): (usize, usize)) {
    // Both branches must be exercised substantially for the test to mean anything.
    assert!(hits > CASES / 5 && misses > CASES / 5, "hits {hits}, misses {misses}");
}

#[test]
fn box_box_agrees_with_sat_reference() {
    assert_mixed(check_kind(1, 1.8, |rng| Shape::new_box([uniform(rng, 0.05, 2.0), uniform(rng, 0.05, 2.0)]).unwrap()));
}

#[test]
fn box_circle_agrees_with_reference() {
    assert_mixed(check_kind(2, 1.8, |rng| Shape::circle(uniform(rng, 0.05, 1.2)).unwrap()));
}

#[test]
fn box_polygon_agrees_with_reference() {
    assert_mixed(check_kind(3, 1.1, random_polygon));
}

#[test]
fn thin_and_large_shapes_agree_with_reference() {
    // Long walls and tiny robots: the regimes where a wrong axis or sign shows.
    assert_mixed(check_kind(4, 1.8, |rng| Shape::new_box([uniform(rng, 2.0, 8.0), uniform(rng, 0.02, 0.2)]).unwrap()));
}

/// parry's contact query (GJK/EPA and SAT inside) as a second opinion, at
/// parry's own accuracy.
#[test]
fn distances_agree_with_parry() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..1000 {
        let shape = match case % 3 {
            0 => Shape::new_box([uniform(&mut rng, 0.1, 2.0), uniform(&mut rng, 0.1, 2.0)]).unwrap(),
            1 => Shape::circle(uniform(&mut rng, 0.1, 1.0)).unwrap(),
            _ => random_polygon(&mut rng),
        };
        let pose = random_pose(&mut rng, [-1.0, -1.0], [1.0, 1.0]);
        let part = random_part(&mut rng, [0.0, 0.0], 1.8);
        let parry_obstacle: Box<dyn ParryShape> = match &shape {
            Shape::Box { size } => Box::new(Cuboid::new(Vector2::new(size[0] / 2.0, size[1] / 2.0))),
            Shape::Circle { radius } => Box::new(Ball::new(*radius)),
            Shape::Polygon { vertices } => Box::new(
                ConvexPolygon::from_convex_polyline(vertices.iter().map(|v| Point2::new(v[0], v[1])).collect())
                    .unwrap(),
            ),
        };
        let world = single_world(shape, pose);
        let ours = world.footprint_signed_distance(&Footprint::one(part), 0.0, f64::INFINITY).distance;
        let robot = Cuboid::new(Vector2::new(part.size[0] / 2.0, part.size[1] / 2.0));
        let c = parry2d_f64::query::contact(
            &Isometry2::new(Vector2::new(part.pose[0], part.pose[1]), part.pose[2]),
            &robot,
            &Isometry2::new(Vector2::new(pose[0], pose[1]), pose[2]),
            parry_obstacle.as_ref(),
            f64::MAX,
        )
        .unwrap()
        .unwrap();
        assert!((c.dist - ours).abs() < 1e-6, "case {case}: parry {} vs ours {ours}", c.dist);
    }
}
