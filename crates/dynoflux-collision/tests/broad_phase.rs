//! The broad phase never changes an answer: every world query against brute
//! force over all obstacles with the independent reference, on random seeded
//! worlds (static and moving obstacles of every kind), states and times.

mod common;

use dynoflux_collision::World;
use dynoflux_dynamics::random::{index, uniform};
use dynoflux_dynamics::{Dynamics, RobotKind};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const LO: [f64; 2] = [0.0, 0.0];
const HI: [f64; 2] = [8.0, 6.0];

/// 10 static and 10 moving obstacles; some reach beyond the bounds.
fn random_world(rng: &mut ChaCha8Rng) -> World {
    let mut obstacles = Vec::new();
    for i in 0..20 {
        let kind = if i < 10 { 0 } else { 1 + i % 4 };
        obstacles.push(common::random_obstacle(rng, kind, [-0.5, -0.5], [8.5, 6.5]));
    }
    World::new(LO, HI, obstacles).unwrap()
}

fn sample(rng: &mut ChaCha8Rng, model: &dyn Dynamics) -> Vec<f64> {
    let mut x = vec![0.0; model.nx()];
    // Slightly beyond the bounds, so that the bounds check is exercised too.
    model.sample_state(rng, [-0.3, -0.3], [8.3, 6.3], &mut x);
    x
}

fn reference_free(world: &World, model: &dyn Dynamics, x: &[f64], t: f64) -> bool {
    world.in_bounds(x) && !common::footprint_hits(&model.footprint(x), world.obstacles(), t)
}

#[test]
fn single_state_queries_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut free, mut blocked) = (0, 0);
    for w in 0..40 {
        let world = random_world(&mut rng);
        for kind in RobotKind::ALL {
            let model = kind.model();
            for q in 0..60 {
                let x = sample(&mut rng, model.as_ref());
                let t = uniform(&mut rng, -2.0, 30.0);
                let fp = model.footprint(&x);
                let expected = reference_free(&world, model.as_ref(), &x, t);
                assert_eq!(world.is_free(model.as_ref(), &x, t), expected, "world {w} {kind} query {q}");
                if expected {
                    free += 1
                } else {
                    blocked += 1
                }

                let d = common::footprint_distance(&fp, world.obstacles(), t);
                let p = world.signed_distance(model.as_ref(), &x, t, f64::INFINITY);
                assert!((p.distance - d).abs() <= 1e-9, "world {w} {kind} query {q}: {} vs {d}", p.distance);
                let o = p.obstacle.unwrap();
                let d_o = common::footprint_distance(&fp, &world.obstacles()[o..=o], t);
                assert!((d_o - d).abs() <= 1e-9, "reported obstacle {o} is not the closest");

                let cutoff = 0.3;
                let pc = world.signed_distance(model.as_ref(), &x, t, cutoff);
                if d < cutoff - 1e-9 {
                    assert!((pc.distance - d).abs() <= 1e-9 && pc.obstacle.is_some());
                } else if d > cutoff + 1e-9 {
                    assert_eq!((pc.distance, pc.obstacle), (cutoff, None));
                }

                let pen = world.penetration(model.as_ref(), &x, t);
                let expected_pen = fp
                    .parts()
                    .iter()
                    .flat_map(|part| {
                        let poly = common::part_polygon(part);
                        world
                            .obstacles()
                            .iter()
                            .map(move |o| -common::signed_distance(&poly, &common::placed_obstacle(o, t)))
                    })
                    .fold(0.0, f64::max);
                assert!((pen - expected_pen).abs() <= 1e-9, "penetration {pen} vs {expected_pen}");
            }
        }
    }
    assert!(free > 1000 && blocked > 1000, "free {free}, blocked {blocked}");
}

/// A short primitive-like sequence: small random steps from a random state.
fn random_sequence(rng: &mut ChaCha8Rng, model: &dyn Dynamics, n: usize) -> Vec<f64> {
    let nx = model.nx();
    let mut x = sample(rng, model);
    let mut out = Vec::with_capacity(n * nx);
    let dir = [uniform(rng, -0.15, 0.15), uniform(rng, -0.15, 0.15)];
    for _ in 0..n {
        out.extend_from_slice(&x);
        x[0] += dir[0];
        x[1] += dir[1];
        for &a in model.angle_indices() {
            x[a] = dynoflux_dynamics::angle::wrap(x[a] + uniform(rng, -0.1, 0.1));
        }
    }
    out
}

#[test]
fn sequence_and_segment_queries_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let (mut clear, mut hit) = (0, 0);
    for w in 0..30 {
        let world = random_world(&mut rng);
        for kind in RobotKind::ALL {
            let model = kind.model();
            let nx = model.nx();
            for q in 0..25 {
                let n = 1 + index(&mut rng, 30);
                let states = random_sequence(&mut rng, model.as_ref(), n);
                let t0 = uniform(&mut rng, -1.0, 25.0);
                let dt = [0.1, 0.05, 0.5][index(&mut rng, 3)];
                let expected = (0..n).find(|&k| {
                    !reference_free(&world, model.as_ref(), &states[k * nx..(k + 1) * nx], t0 + k as f64 * dt)
                });
                assert_eq!(
                    world.first_collision(model.as_ref(), &states, t0, dt),
                    expected,
                    "world {w} {kind} seq {q}"
                );
                if expected.is_some() {
                    hit += 1
                } else {
                    clear += 1
                }

                if n >= 2 {
                    let (a, b) = (&states[..nx], &states[nx..2 * nx]);
                    let substeps = 1 + index(&mut rng, 8);
                    let mut x = vec![0.0; nx];
                    let mut expected_pen = 0.0f64;
                    for i in 1..=substeps {
                        let s = i as f64 / (substeps + 1) as f64;
                        model.interpolate(a, b, s, &mut x);
                        let d = common::footprint_distance(&model.footprint(&x), world.obstacles(), t0 + s * dt);
                        expected_pen = expected_pen.max(-d);
                    }
                    let pen = world.max_penetration_on_segment(model.as_ref(), a, b, t0, dt, substeps);
                    assert!((pen - expected_pen).abs() <= 1e-9, "segment: {pen} vs {expected_pen}");
                    assert_eq!(world.max_penetration_on_segment(model.as_ref(), a, b, t0, dt, 0), 0.0);
                }
            }
        }
    }
    assert!(clear > 300 && hit > 300, "clear {clear}, hit {hit}");
}

#[test]
fn bad_input_is_not_free() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let world = random_world(&mut rng);
    let model = RobotKind::Unicycle1.model();
    let m = model.as_ref();
    assert!(!world.is_free(m, &[f64::NAN, 1.0, 0.0], 0.0));
    assert!(!world.is_free(m, &[1.0, 1.0, f64::NAN], 0.0));
    assert!(!world.is_free(m, &[1.0, 1.0, 0.0], f64::NAN));
    assert_eq!(world.penetration(m, &[1.0, 1.0, f64::INFINITY], 0.0), f64::INFINITY);
    assert_eq!(world.signed_distance(m, &[1.0, 1.0, f64::NAN], 0.0, 1.0).distance, f64::NEG_INFINITY);
    // A bad second state: the answer is 1 unless the first state already collides.
    let first_free = world.is_free(m, &[1.0, 1.0, 0.0], 0.0);
    let expected = Some(if first_free { 1 } else { 0 });
    assert_eq!(world.first_collision(m, &[1.0, 1.0, 0.0, f64::NAN, 1.0, 0.0], 0.0, 0.1), expected);
    assert_eq!(world.first_collision(m, &[], 0.0, 0.1), None);
    // Too-short slices are answered, not panicked on.
    assert!(!world.is_free(m, &[1.0, 1.0], 0.0));
    assert!(!world.in_bounds(&[1.0]));
    assert_eq!(world.bounds_violation(&[1.0]), f64::INFINITY);
    assert_eq!(world.penetration(m, &[1.0, 1.0], 0.0), f64::INFINITY);
    assert_eq!(world.max_penetration_on_segment(m, &[1.0, 1.0, 0.0], &[1.0], 0.0, 0.1, 3), f64::INFINITY);
    assert_eq!(world.bounds_violation(&[-1.0, 3.0]), 1.0);
    assert_eq!(world.bounds_violation(&[1.0, 3.0]), 0.0);
}

#[test]
fn world_bounds_validation() {
    assert_eq!(
        World::new([0.0, 5.0], [1.0, 3.0], vec![]).unwrap_err().to_string(),
        "min must be below max: min[1] = 5 >= max[1] = 3"
    );
    assert_eq!(
        World::new([0.0, 0.0], [f64::INFINITY, 3.0], vec![]).unwrap_err().to_string(),
        "max must be finite: max[0] = inf"
    );
    let empty = World::new([0.0, 0.0], [1.0, 1.0], vec![]).unwrap();
    let model = RobotKind::Unicycle1.model();
    assert!(empty.is_free(model.as_ref(), &[0.5, 0.5, 0.0], 0.0));
    assert!(!empty.is_free(model.as_ref(), &[1.5, 0.5, 0.0], 0.0));
    let p = empty.signed_distance(model.as_ref(), &[0.5, 0.5, 0.0], 0.0, f64::INFINITY);
    assert_eq!((p.distance, p.obstacle), (f64::INFINITY, None));
}

#[test]
fn a_deep_static_tree_matches_brute_force() {
    // 300 small static obstacles: a tree of depth about 8.
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let obstacles = (0..300)
        .map(|_| {
            let shape =
                dynoflux_collision::Shape::new_box([uniform(&mut rng, 0.05, 0.4), uniform(&mut rng, 0.05, 0.4)])
                    .unwrap();
            let pose = common::random_pose(&mut rng, [0.0, 0.0], [20.0, 20.0]);
            dynoflux_collision::Obstacle::new(shape, dynoflux_collision::Motion::Static { pose }).unwrap()
        })
        .collect();
    let world = World::new([0.0, 0.0], [20.0, 20.0], obstacles).unwrap();
    let model = RobotKind::CarWithTrailer.model();
    let (mut free, mut blocked) = (0, 0);
    for q in 0..400 {
        let mut x = vec![0.0; model.nx()];
        model.sample_state(&mut rng, [0.0, 0.0], [20.0, 20.0], &mut x);
        let expected = reference_free(&world, model.as_ref(), &x, 0.0);
        assert_eq!(world.is_free(model.as_ref(), &x, 0.0), expected, "query {q}");
        if expected {
            free += 1
        } else {
            blocked += 1
        }
        let d = common::footprint_distance(&model.footprint(&x), world.obstacles(), 0.0);
        let p = world.signed_distance(model.as_ref(), &x, 0.0, f64::INFINITY);
        assert!((p.distance - d).abs() <= 1e-9, "query {q}: {} vs {d}", p.distance);
        let pc = world.signed_distance(model.as_ref(), &x, 0.0, 0.2);
        assert!((pc.distance - d.min(0.2)).abs() <= 1e-9, "query {q}: cutoff {} vs {d}", pc.distance);
    }
    assert!(free > 60 && blocked > 60, "free {free}, blocked {blocked}");
}
