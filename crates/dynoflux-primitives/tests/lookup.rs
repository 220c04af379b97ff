//! The primitive index equals a brute-force scan, forward and reverse, for
//! all four robots.

use dynoflux_dynamics::random::{uniform, unit};
use dynoflux_dynamics::{Dynamics, RobotKind};
use dynoflux_primitives::generator::generate_random_set;
use dynoflux_primitives::{Direction, Origin, PrimitiveIndex, PrimitiveSet, RandomParams};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// The discontinuity of applying `anchor` (reached `k_dt` after the
/// primitive's first state) at `x`, written out independently of the index.
fn brute_discontinuity(model: &dyn Dynamics, x: &[f64], anchor: &[f64], k_dt: f64) -> f64 {
    let mut a = anchor.to_vec();
    let off = model.offset_to(x, &a, k_dt);
    model.shift_state(&mut a, &off, k_dt);
    // The invariant components now match x.
    for &j in model.offset_indices() {
        assert!((a[j] - x[j]).abs() < 1e-9);
    }
    model.distance(x, &a)
}

fn brute(model: &dyn Dynamics, set: &PrimitiveSet, dir: Direction, x: &[f64], delta: f64) -> Vec<u32> {
    let mut out = Vec::new();
    for (i, p) in set.primitives.iter().enumerate() {
        let (anchor, k_dt) = match dir {
            Direction::Forward => (p.first(), 0.0),
            Direction::Reverse => (p.last(), p.n_steps() as f64 * model.dt()),
        };
        if brute_discontinuity(model, x, anchor, k_dt) <= delta {
            out.push(i as u32);
        }
    }
    out
}

/// Query states: uniform states, and states close to primitive anchors so
/// that the radius boundary is exercised.
fn query_states(model: &dyn Dynamics, set: &PrimitiveSet, rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec<f64>> {
    let nx = model.nx();
    let mut states = Vec::with_capacity(n);
    for k in 0..n {
        let mut x = vec![0.0; nx];
        model.sample_state(rng, [-3.0, -3.0], [3.0, 3.0], &mut x);
        if k % 2 == 1 {
            let i = (unit(rng) * set.len() as f64) as usize;
            let p = &set.primitives[i];
            let anchor = if k % 4 == 1 { p.first() } else { p.last() };
            for j in 0..nx {
                if !model.offset_indices().contains(&j) {
                    x[j] = anchor[j] + uniform(rng, -0.2, 0.2);
                }
            }
        }
        states.push(x);
    }
    states
}

fn check_robot(robot: RobotKind, count: usize, queries: usize) {
    let model = robot.model();
    let m = model.as_ref();
    let set = generate_random_set(m, &RandomParams::for_robot(robot), 77, count).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4242);
    let states = query_states(m, &set, &mut rng, queries);
    for dir in [Direction::Forward, Direction::Reverse] {
        let index = PrimitiveIndex::build(&set, m, dir).unwrap();
        assert_eq!(index.len(), set.len());
        let mut out = Vec::new();
        let mut hits = 0;
        for x in &states {
            for delta in [0.0, 0.05, 0.15, 0.3, 0.6, 2.0] {
                index.query(x, delta, &mut out);
                let expected = brute(m, &set, dir, x, delta);
                assert_eq!(out, expected, "{robot} {dir:?} delta {delta} x {x:?}");
                hits += out.len();
            }
        }
        assert!(hits > queries, "{robot} {dir:?}: the test must find primitives ({hits})");
    }
}

#[test]
fn lookup_equals_brute_force_unicycle1() {
    check_robot(RobotKind::Unicycle1, 600, 300);
}

#[test]
fn lookup_equals_brute_force_unicycle2() {
    check_robot(RobotKind::Unicycle2, 600, 300);
}

#[test]
fn lookup_equals_brute_force_car() {
    check_robot(RobotKind::CarWithTrailer, 600, 300);
}

#[test]
fn lookup_equals_brute_force_planar_rotor() {
    check_robot(RobotKind::PlanarRotor, 600, 300);
}

#[test]
fn index_handles_many_identical_anchors() {
    // 300 copies of one primitive plus a few others: the k-d tree must build
    // and return every copy.
    let robot = RobotKind::Unicycle2;
    let model = robot.model();
    let m = model.as_ref();
    let base = generate_random_set(m, &RandomParams::for_robot(robot), 1, 5).unwrap();
    let mut drawn: Vec<_> = (0..300).map(|d| (Origin { draw: d, piece: 0 }, base.primitives[0].clone())).collect();
    drawn.extend(
        base.primitives[1..].iter().cloned().enumerate().map(|(i, p)| (Origin { draw: 300 + i as u32, piece: 0 }, p)),
    );
    let set = PrimitiveSet::assemble(m, base.header.generator.clone(), 1, drawn).unwrap();
    let index = PrimitiveIndex::forward(&set, m).unwrap();
    let x = set.primitives[0].first().to_vec();
    let mut out = Vec::new();
    index.query(&x, 1e-12, &mut out);
    assert!(out.len() >= 300, "{}", out.len());
    assert_eq!(out, brute(m, &set, Direction::Forward, &x, 1e-12));
}

#[test]
fn empty_set_and_bad_delta_give_no_results() {
    let model = RobotKind::Unicycle1.model();
    let m = model.as_ref();
    let mut set = generate_random_set(m, &RandomParams::for_robot(RobotKind::Unicycle1), 1, 3).unwrap();
    let index = PrimitiveIndex::forward(&set, m).unwrap();
    let mut out = vec![7];
    index.query(&[0.0, 0.0, 0.0], f64::NAN, &mut out);
    assert!(out.is_empty());
    index.query(&[0.0, 0.0, 0.0], -1.0, &mut out);
    assert!(out.is_empty());
    set.truncate(0);
    let empty = PrimitiveIndex::reverse(&set, m).unwrap();
    empty.query(&[0.0, 0.0, 0.0], 10.0, &mut out);
    assert!(out.is_empty());
    let other = RobotKind::PlanarRotor.model();
    assert!(PrimitiveIndex::forward(&set, other.as_ref()).is_err());
}
