//! The random generator and the spread ordering.

use dynoflux_dynamics::{Dynamics, RobotKind};
use dynoflux_primitives::generator::{generate_random_set, random_primitive};
use dynoflux_primitives::spread::{primitive_distance, spread_order};
use dynoflux_primitives::{PrimitiveError, PrimitiveSet, RandomParams, SetStats};

#[test]
fn random_primitives_are_feasible_canonical_rollouts_of_the_requested_length() {
    for robot in RobotKind::ALL {
        let model = robot.model();
        let m = model.as_ref();
        let params = RandomParams::for_robot(robot);
        let set = generate_random_set(m, &params, 3, 300).unwrap();
        set.validate(m, 0.0).unwrap();
        for p in &set.primitives {
            let n = p.n_steps() as u32;
            assert!((params.min_steps..=params.max_steps).contains(&n), "{robot}: {n} steps");
            assert_eq!(p.replay_error(m), 0.0);
            assert_eq!(p.canonical_error(m), 0.0);
            assert_eq!(p.bound_violation(m), 0.0);
        }
    }
}

#[test]
fn car_primitives_respect_the_hitch_limit() {
    let robot = RobotKind::CarWithTrailer;
    let model = robot.model();
    let set = generate_random_set(model.as_ref(), &RandomParams::for_robot(robot), 12, 400).unwrap();
    for p in &set.primitives {
        for k in 0..=p.n_steps() {
            let x = p.state(k);
            let hitch = dynoflux_dynamics::angle::diff(x[3], x[2]);
            assert!(hitch.abs() <= std::f64::consts::FRAC_PI_4, "hitch {hitch}");
        }
    }
}

#[test]
fn draws_are_deterministic_and_independent() {
    let robot = RobotKind::PlanarRotor;
    let model = robot.model();
    let params = RandomParams::for_robot(robot);
    let a = random_primitive(model.as_ref(), &params, 5, 17).unwrap();
    let b = random_primitive(model.as_ref(), &params, 5, 17).unwrap();
    let c = random_primitive(model.as_ref(), &params, 5, 18).unwrap();
    let d = random_primitive(model.as_ref(), &params, 6, 17).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(a, d);
}

#[test]
fn random_sets_include_waiting_and_slow_motions() {
    for robot in RobotKind::ALL {
        let model = robot.model();
        let set = generate_random_set(model.as_ref(), &RandomParams::for_robot(robot), 21, 500).unwrap();
        let stats = SetStats::of(&set);
        assert!(stats.stationary_share > 0.0, "{robot}: no waiting primitive");
        // A primitive that does not move at all (exact wait).
        let waits = set.primitives.iter().filter(|p| p.first()[..2] == p.last()[..2]).count();
        assert!(waits > 0, "{robot}: no exact wait");
        // Slow motions: mean speed below 10 % of the largest in the set.
        let speeds: Vec<f64> =
            set.primitives.iter().map(|p| (p.last()[0].hypot(p.last()[1])) / p.duration(model.dt())).collect();
        let top = speeds.iter().cloned().fold(0.0, f64::max);
        assert!(speeds.iter().any(|&s| s > 0.0 && s < 0.1 * top), "{robot}: no slow motion");
        // Varied durations.
        assert!(stats.steps_histogram.len() >= 10, "{robot}: durations not varied");
    }
}

#[test]
fn unicycle1_turns_in_place() {
    let robot = RobotKind::Unicycle1;
    let model = robot.model();
    let set = generate_random_set(model.as_ref(), &RandomParams::for_robot(robot), 2, 300).unwrap();
    let turns = set.primitives.iter().filter(|p| p.last()[..2] == [0.0, 0.0] && p.last()[2] != p.first()[2]).count();
    assert!(turns > 0);
}

#[test]
fn bad_parameters_are_errors() {
    let model = RobotKind::Unicycle1.model();
    let mut p = RandomParams::for_robot(RobotKind::Unicycle1);
    p.min_steps = 30;
    assert!(matches!(random_primitive(model.as_ref(), &p, 1, 0), Err(PrimitiveError::BadParameters(_))));
    let mut p = RandomParams::for_robot(RobotKind::Unicycle1);
    p.p_wait = 0.9;
    p.p_slow = 0.9;
    assert!(random_primitive(model.as_ref(), &p, 1, 0).is_err());
    let mut p = RandomParams::for_robot(RobotKind::Unicycle1);
    p.rest_components = vec![3];
    assert!(random_primitive(model.as_ref(), &p, 1, 0).is_err());
}

/// Greedy farthest-point property: the k-th element maximises the distance to
/// the nearest of the first k - 1 elements among all elements not yet taken.
#[test]
fn spread_order_is_greedy_farthest_point() {
    for robot in RobotKind::ALL {
        let model = robot.model();
        let m: &dyn Dynamics = model.as_ref();
        let set = generate_random_set(m, &RandomParams::for_robot(robot), 8, 80).unwrap();
        let prims: Vec<_> = set.primitives.iter().collect();
        // The assembled set is already in spread order, so re-ordering it
        // must start with element 0 and be the identity.
        let order = spread_order(m, &prims);
        assert_eq!(order, (0..prims.len()).collect::<Vec<_>>(), "{robot}");
        for k in 1..prims.len() {
            let gap =
                |i: usize| (0..k).map(|j| primitive_distance(m, prims[j], prims[i])).fold(f64::INFINITY, f64::min);
            let chosen = gap(k);
            for i in k + 1..prims.len() {
                assert!(gap(i) <= chosen, "{robot}: element {i} is farther than the chosen {k}");
            }
        }
    }
}

#[test]
fn truncate_keeps_the_spread_prefix() {
    let robot = RobotKind::Unicycle2;
    let model = robot.model();
    let full = generate_random_set(model.as_ref(), &RandomParams::for_robot(robot), 4, 50).unwrap();
    let mut small = full.clone();
    small.truncate(10);
    assert_eq!(small.len(), 10);
    assert_eq!(small.header.count, 10);
    assert_eq!(&small.primitives[..], &full.primitives[..10]);
    assert_eq!(&small.origins[..], &full.origins[..10]);
    assert_ne!(small.header.content_hash, full.header.content_hash);
    let back = PrimitiveSet::from_bytes(&small.to_bytes(), std::path::Path::new("t.dfp")).unwrap();
    assert_eq!(back, small);
}

mod time_optimal {
    use dynoflux_dynamics::RobotKind;
    use dynoflux_primitives::generator::{TimeOptimalParams, generate_time_optimal_set, time_optimal_draw};
    use dynoflux_primitives::{Generator, GeneratorKind, PrimitiveError};

    #[test]
    fn draws_give_canonical_feasible_pieces_of_the_requested_length() {
        for robot in RobotKind::ALL {
            let model = robot.model();
            let m = model.as_ref();
            let params = TimeOptimalParams::for_robot(robot);
            let mut pieces = 0;
            for draw in 0..4 {
                let d = time_optimal_draw(m, &params, 9, draw).unwrap();
                if d.horizon.is_none() {
                    assert!(d.pieces.is_empty());
                }
                for p in &d.pieces {
                    let n = p.n_steps() as u32;
                    assert!((params.min_piece..=params.max_piece).contains(&n), "{robot}: {n}");
                    assert_eq!(p.replay_error(m), 0.0);
                    assert_eq!(p.canonical_error(m), 0.0);
                    assert_eq!(p.bound_violation(m), 0.0);
                }
                assert!(d.pieces.len() <= params.max_pieces as usize);
                pieces += d.pieces.len();
            }
            if robot == RobotKind::Unicycle1 {
                assert!(pieces > 0, "the unicycle's problems are easy");
            }
        }
    }

    #[test]
    fn the_shortest_feasible_horizon_is_kept() {
        let robot = RobotKind::Unicycle1;
        let model = robot.model();
        let params = TimeOptimalParams::for_robot(robot);
        for draw in 0..6 {
            let d = time_optimal_draw(model.as_ref(), &params, 3, draw).unwrap();
            let Some(h) = d.horizon else { continue };
            // Every shorter horizon alone is infeasible.
            for &shorter in params.horizons.iter().filter(|&&s| s < h) {
                let only = TimeOptimalParams { horizons: vec![shorter], ..params.clone() };
                assert_eq!(time_optimal_draw(model.as_ref(), &only, 3, draw).unwrap().horizon, None);
            }
        }
    }

    #[test]
    fn sets_are_deterministic() {
        let robot = RobotKind::Unicycle1;
        let model = robot.model();
        let params = TimeOptimalParams::for_robot(robot);
        let a = generate_time_optimal_set(model.as_ref(), &params, 4, 25).unwrap();
        let b = generate_time_optimal_set(model.as_ref(), &params, 4, 25).unwrap();
        assert_eq!(a.len(), 25);
        assert_eq!(a.to_bytes(), b.to_bytes());
        assert_eq!(a.header.generator.kind(), GeneratorKind::TimeOptimal);
        assert!(matches!(a.header.generator, Generator::TimeOptimal(_)));
        a.validate(model.as_ref(), 0.0).unwrap();
    }

    #[test]
    fn bad_parameters_are_errors() {
        let model = RobotKind::Unicycle1.model();
        let mut p = TimeOptimalParams::for_robot(RobotKind::Unicycle1);
        p.horizons.clear();
        assert!(matches!(time_optimal_draw(model.as_ref(), &p, 1, 0), Err(PrimitiveError::BadParameters(_))));
        let mut p = TimeOptimalParams::for_robot(RobotKind::Unicycle1);
        p.min_piece = 30;
        assert!(time_optimal_draw(model.as_ref(), &p, 1, 0).is_err());
    }
}
