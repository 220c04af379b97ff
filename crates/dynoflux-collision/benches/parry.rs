//! Our collision queries against parry2d-f64's on the same pairs, so that the
//! reason the collision crate keeps its own narrow phase stays measured
//! (`src/lib.rs`, docs/results.md).
//!
//! One rotated 1.0 m x 0.6 m box (static, pose `[0.2, -0.1, 0.5]`) and 4096
//! random unicycle1 states around it (x, y uniform in `[-1.5, 1.5]`, heading
//! uniform), about half of them in contact. Each side gets the same input,
//! the state, and computes the robot's footprint from it:
//! - `is_free/ours`: `World::is_free` (bounds, footprint, broad phase, exact
//!   separating-axis test);
//! - `is_free/parry`: the footprint's box as a parry `Cuboid` at its
//!   `Isometry2`, `query::intersection_test` against the obstacle's cuboid
//!   (narrow phase only: no bounds, no broad phase);
//! - `footprint_free/ours` and `footprint_free/parry`: the same from
//!   footprints computed beforehand (`World::footprint_free`: placement,
//!   broad phase, exact test; parry: placement, test);
//! - `distance/ours`: `World::signed_distance` with no cutoff (distance,
//!   normal, witness and the gradient with respect to the state);
//! - `distance/parry`: `query::contact` with an infinite prediction
//!   distance (distance, normal and witness points; no gradient).
//!
//! Run: `cargo bench -p dynoflux-collision --bench parry -- --quick`.

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dynoflux_collision::{Motion, Obstacle, Shape, World};
use dynoflux_dynamics::random::uniform;
use dynoflux_dynamics::{Dynamics, RobotKind};
use parry2d_f64::na::{Isometry2, Vector2};
use parry2d_f64::query;
use parry2d_f64::shape::Cuboid;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const QUERIES: usize = 4096;
const OBSTACLE_SIZE: [f64; 2] = [1.0, 0.6];
const OBSTACLE_POSE: [f64; 3] = [0.2, -0.1, 0.5];

/// The robot's (only) footprint box at `x` as parry geometry.
fn parry_robot(model: &dyn Dynamics, x: &[f64]) -> (Isometry2<f64>, Cuboid) {
    let fp = model.footprint(x);
    let part = &fp.parts()[0];
    let iso = Isometry2::new(Vector2::new(part.pose[0], part.pose[1]), part.pose[2]);
    (iso, Cuboid::new(Vector2::new(part.size[0] / 2.0, part.size[1] / 2.0)))
}

fn bench(c: &mut Criterion) {
    let model = RobotKind::Unicycle1.model();
    let m: &dyn Dynamics = model.as_ref();
    let obstacle =
        Obstacle::new(Shape::new_box(OBSTACLE_SIZE).unwrap(), Motion::Static { pose: OBSTACLE_POSE }).unwrap();
    let world = World::new([-10.0, -10.0], [10.0, 10.0], vec![obstacle]).unwrap();
    let obstacle_iso = Isometry2::new(Vector2::new(OBSTACLE_POSE[0], OBSTACLE_POSE[1]), OBSTACLE_POSE[2]);
    let obstacle_shape = Cuboid::new(Vector2::new(OBSTACLE_SIZE[0] / 2.0, OBSTACLE_SIZE[1] / 2.0));

    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let states: Vec<[f64; 3]> = (0..QUERIES)
        .map(|_| [uniform(&mut rng, -1.5, 1.5), uniform(&mut rng, -1.5, 1.5), uniform(&mut rng, -PI, PI)])
        .collect();

    // Both sides must give the same answers, or the comparison means nothing.
    let mut hits = 0;
    for x in &states {
        let (iso, robot) = parry_robot(m, x);
        let theirs = query::intersection_test(&iso, &robot, &obstacle_iso, &obstacle_shape).unwrap();
        assert_eq!(!world.is_free(m, x, 0.0), theirs, "state {x:?}");
        let ours = world.signed_distance(m, x, 0.0, f64::INFINITY).distance;
        let contact = query::contact(&iso, &robot, &obstacle_iso, &obstacle_shape, f64::MAX).unwrap().unwrap();
        assert!((ours - contact.dist).abs() < 1e-9, "state {x:?}: {ours} vs {}", contact.dist);
        hits += usize::from(theirs);
    }
    let obstacle_box = world.obstacles()[0].all_time_aabb();
    let exact_tests = states
        .iter()
        .filter(|x| {
            let part = m.footprint(*x).parts()[0];
            let (sin, cos) = part.pose[2].sin_cos();
            let (hx, hy) = (part.size[0] / 2.0, part.size[1] / 2.0);
            let extent = [hx * cos.abs() + hy * sin.abs(), hx * sin.abs() + hy * cos.abs()];
            let lo = [part.pose[0] - extent[0], part.pose[1] - extent[1]];
            let hi = [part.pose[0] + extent[0], part.pose[1] + extent[1]];
            lo[0] <= obstacle_box.max[0]
                && hi[0] >= obstacle_box.min[0]
                && lo[1] <= obstacle_box.max[1]
                && hi[1] >= obstacle_box.min[1]
        })
        .count();
    println!("{hits} of {QUERIES} states in contact, {exact_tests} reach the exact test (bounding boxes overlap)");

    let mut g = c.benchmark_group("parry");
    g.measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(QUERIES as u64));
    g.bench_function("is_free/ours", |b| {
        b.iter(|| states.iter().filter(|x| world.is_free(m, black_box(*x), 0.0)).count())
    });
    g.bench_function("is_free/parry", |b| {
        b.iter(|| {
            states
                .iter()
                .filter(|x| {
                    let (iso, robot) = parry_robot(m, black_box(*x));
                    !query::intersection_test(&iso, &robot, &obstacle_iso, &obstacle_shape).unwrap()
                })
                .count()
        })
    });
    // From footprints computed beforehand: ours places the part (sin, cos),
    // runs the broad phase and the exact test; parry's side places the part
    // (an `Isometry2` from the same pose) and runs its test.
    let footprints: Vec<_> = states.iter().map(|x| m.footprint(x)).collect();
    g.bench_function("footprint_free/ours", |b| {
        b.iter(|| footprints.iter().filter(|fp| world.footprint_free(black_box(fp), 0.0)).count())
    });
    // Our query without its exact test: the obstacle moved 100 m away, so
    // the broad phase rejects every state. The difference to the line above
    // is the cost of the exact tests for the states whose box overlaps the
    // obstacle's bounding box.
    let far_obstacle = Obstacle::new(
        Shape::new_box(OBSTACLE_SIZE).unwrap(),
        Motion::Static { pose: [OBSTACLE_POSE[0] + 100.0, OBSTACLE_POSE[1], OBSTACLE_POSE[2]] },
    )
    .unwrap();
    let far = World::new([-10.0, -10.0], [200.0, 10.0], vec![far_obstacle]).unwrap();
    g.bench_function("footprint_free/ours_broad_phase_only", |b| {
        b.iter(|| footprints.iter().filter(|fp| far.footprint_free(black_box(fp), 0.0)).count())
    });
    g.bench_function("footprint_free/parry", |b| {
        b.iter(|| {
            footprints
                .iter()
                .filter(|fp| {
                    let part = &black_box(fp).parts()[0];
                    let iso = Isometry2::new(Vector2::new(part.pose[0], part.pose[1]), part.pose[2]);
                    let robot = Cuboid::new(Vector2::new(part.size[0] / 2.0, part.size[1] / 2.0));
                    !query::intersection_test(&iso, &robot, &obstacle_iso, &obstacle_shape).unwrap()
                })
                .count()
        })
    });
    g.bench_function("distance/ours", |b| {
        b.iter(|| {
            states.iter().map(|x| world.signed_distance(m, black_box(x), 0.0, f64::INFINITY).gradient[2]).sum::<f64>()
        })
    });
    g.bench_function("distance/parry", |b| {
        b.iter(|| {
            states
                .iter()
                .map(|x| {
                    let (iso, robot) = parry_robot(m, black_box(x));
                    query::contact(&iso, &robot, &obstacle_iso, &obstacle_shape, f64::MAX).unwrap().unwrap().dist
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
