//! Seeded property tests of the four models: Jacobians against central finite
//! differences, the lower-bound time against real rollouts, angle wrapping,
//! distance symmetry and the rotor's closed-form invariance.

use dynoflux_dynamics::random::uniform;
use dynoflux_dynamics::{Dynamics, RobotKind, angle};
use nalgebra::DMatrix;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn random_control(m: &dyn Dynamics, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..m.nu()).map(|i| uniform(rng, m.control_lower()[i], m.control_upper()[i])).collect()
}

fn random_state(m: &dyn Dynamics, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; m.nx()];
    m.sample_state(rng, [-3.0, -3.0], [3.0, 3.0], &mut x);
    x
}

#[test]
fn jacobians_match_central_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for robot in RobotKind::ALL {
        let m = robot.model();
        let (nx, nu) = (m.nx(), m.nu());
        let mut fx = DMatrix::zeros(nx, nx);
        let mut fu = DMatrix::zeros(nx, nu);
        let (mut xp, mut xm) = (vec![0.0; nx], vec![0.0; nx]);
        let mut diff = vec![0.0; nx];
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for _ in 0..500 {
            let x = random_state(m.as_ref(), &mut rng);
            let u = random_control(m.as_ref(), &mut rng);
            m.step_jacobians(&x, &u, &mut fx, &mut fu);
            for j in 0..nx + nu {
                let (mut x1, mut x2, mut u1, mut u2) = (x.clone(), x.clone(), u.clone(), u.clone());
                if j < nx {
                    x1[j] += h;
                    x2[j] -= h;
                } else {
                    u1[j - nx] += h;
                    u2[j - nx] -= h;
                }
                m.step(&x1, &u1, &mut xp);
                m.step(&x2, &u2, &mut xm);
                // Difference on the manifold, so a wrap between the two does not count.
                m.state_difference(&xm, &xp, &mut diff);
                for i in 0..nx {
                    let fd = diff[i] / (2.0 * h);
                    let an = if j < nx { fx[(i, j)] } else { fu[(i, j - nx)] };
                    let scale = 1.0 + an.abs();
                    worst = worst.max((fd - an).abs() / scale);
                    assert!((fd - an).abs() <= 1e-5 * scale, "{robot}: d x'[{i}] / d z[{j}]: analytic {an}, fd {fd}");
                }
            }
        }
        assert!(worst < 1e-5);
    }
}

#[test]
fn lower_bound_time_never_exceeds_a_real_duration() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for robot in RobotKind::ALL {
        let m = robot.model();
        let mut checked = 0;
        for _ in 0..300 {
            let x0 = random_state(m.as_ref(), &mut rng);
            let k = 1 + dynoflux_dynamics::random::index(&mut rng, 40);
            let mut controls = Vec::new();
            for _ in 0..k {
                let mut u = random_control(m.as_ref(), &mut rng);
                if robot == RobotKind::PlanarRotor {
                    // Dynobench's rotor bound is a heuristic ("for the heuristic only"
                    // in its model file): it divides |d omega| by 20 rad/s^2, |d v| by
                    // 20 m/s^2 per axis and the distance by 4 m/s, while the dynamics
                    // reach 216.8 rad/s^2, 22.6 m/s^2 and 5.7 m/s. We keep Dynobench's
                    // definition and test it where its assumptions hold: total thrust
                    // <= 2 (|accel| <= 19.6 m/s^2), |u1 - u2| <= 0.119 (<= 19.9 rad/s^2),
                    // speed <= 4 m/s (checked below).
                    u[0] = uniform(&mut rng, 0.0, 0.94);
                    u[1] = (u[0] + uniform(&mut rng, -0.119, 0.119)).max(0.0);
                }
                controls.extend(u);
            }
            let states = m.rollout(&x0, &controls);
            // The bound holds for feasible motions: the velocity bounds must
            // hold along the way (t_lb divides by them).
            // The rotor's bound divides the distance by max_vel = 4 m/s, while its
            // box allows |vx|, |vy| <= 4 each: admissible only at speeds <= 4 m/s.
            let too_fast = |x: &[f64]| robot == RobotKind::PlanarRotor && x[3].hypot(x[4]) > 4.0;
            if states.chunks(m.nx()).any(|x| m.state_violation(x) > 0.0 || too_fast(x)) {
                continue;
            }
            checked += 1;
            let xk = &states[k * m.nx()..];
            let t = m.lower_bound_time(&x0, xk);
            assert!(
                t <= k as f64 * m.dt() + 1e-9,
                "{robot}: t_lb {t} > {} for {k} steps from {x0:?} to {xk:?}",
                k as f64 * m.dt()
            );
            assert!(t >= 0.0);
        }
        assert!(checked >= 100, "{robot}: only {checked} feasible rollouts");
    }
}

#[test]
fn steps_wrap_angles_across_pi() {
    for robot in RobotKind::ALL {
        let m = robot.model();
        let mut x = vec![0.0; m.nx()];
        x[2] = std::f64::consts::PI - 1e-3;
        // Turn counter-clockwise hard enough to cross +pi in one or a few steps.
        let mut out = vec![0.0; m.nx()];
        let mut u = m.neutral_control().to_vec();
        match robot {
            RobotKind::Unicycle1 => u = vec![0.0, 0.5],
            RobotKind::Unicycle2 => x[4] = 0.5,
            RobotKind::CarWithTrailer => {
                x[3] = x[2];
                u = vec![0.5, 1.0];
            }
            RobotKind::PlanarRotor => x[5] = 8.0,
        }
        m.step(&x, &u, &mut out);
        for &i in m.angle_indices() {
            assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&out[i]), "{robot}: {}", out[i]);
        }
        assert!(out[2] < 0.0, "{robot}: theta should have wrapped to near -pi, got {}", out[2]);
        // One step turns by at most |omega| dt (the car: v tan(phi) / l dt = 0.31 rad).
        assert!(angle::distance(out[2], x[2]) < 0.35);
    }
}

#[test]
fn distance_is_symmetric_and_zero_on_equal_states() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for robot in RobotKind::ALL {
        let m = robot.model();
        for _ in 0..500 {
            let a = random_state(m.as_ref(), &mut rng);
            let b = random_state(m.as_ref(), &mut rng);
            assert_eq!(m.distance(&a, &a), 0.0);
            assert!((m.distance(&a, &b) - m.distance(&b, &a)).abs() < 1e-12);
            assert!(m.distance(&a, &b) > 0.0);
            // Angles that differ by a full turn are the same point.
            let mut c = a.clone();
            c[2] += std::f64::consts::TAU;
            assert!(m.distance(&a, &c) < 1e-12, "{robot}");
            assert_eq!(m.lower_bound_time(&a, &a), 0.0);
        }
    }
}

#[test]
fn translation_invariance_holds_for_rollouts() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for robot in RobotKind::ALL {
        let m = robot.model();
        let nx = m.nx();
        for _ in 0..50 {
            let mut x0 = random_state(m.as_ref(), &mut rng);
            m.canonicalize(&mut x0);
            let mut controls = Vec::new();
            for _ in 0..15 {
                controls.extend(random_control(m.as_ref(), &mut rng));
            }
            let prim = m.rollout(&x0, &controls);
            let anchor = random_state(m.as_ref(), &mut rng);
            // Forward application: anchor on the first state.
            let off = m.offset_to(&anchor, &prim[..nx], 0.0);
            let mut start = prim[..nx].to_vec();
            m.shift_state(&mut start, &off, 0.0);
            let replay = m.rollout(&start, &controls);
            for k in 0..=15 {
                let mut s = prim[k * nx..(k + 1) * nx].to_vec();
                m.shift_state(&mut s, &off, k as f64 * m.dt());
                for i in 0..nx {
                    let e = (s[i] - replay[k * nx + i]).abs();
                    assert!(e < 1e-12, "{robot}: state {k} component {i}: {e:e}");
                }
            }
            for &j in m.offset_indices() {
                assert!((start[j] - anchor[j]).abs() < 1e-12);
            }
            // Reverse application: anchor on the last state.
            let n_dt = 15.0 * m.dt();
            let off = m.offset_to(&anchor, &prim[15 * nx..], n_dt);
            let mut last = prim[15 * nx..].to_vec();
            m.shift_state(&mut last, &off, n_dt);
            for &j in m.offset_indices() {
                assert!((last[j] - anchor[j]).abs() < 1e-12, "{robot}: reverse anchor component {j}");
            }
        }
    }
}

#[test]
fn car_hitch_limit_and_sampling() {
    let car = dynoflux_dynamics::CarWithTrailer::default();
    assert!(car.hitch_ok(&[0.0, 0.0, 0.7, 0.0]));
    assert!(!car.hitch_ok(&[0.0, 0.0, 0.8, 0.0]));
    // Across the wrap: theta0 = pi - 0.1, theta1 = -pi + 0.1 is a 0.2 rad hitch angle.
    assert!(car.hitch_ok(&[0.0, 0.0, std::f64::consts::PI - 0.1, -std::f64::consts::PI + 0.1]));
    assert!(car.constraint_violation(&[0.0, 0.0, 1.0, 0.0]) > 0.2);
    assert!(car.state_violation(&[0.0, 0.0, f64::NAN, 0.0]).is_infinite());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut x = [0.0; 4];
    for _ in 0..1000 {
        car.sample_state(&mut rng, [0.0, 0.0], [1.0, 1.0], &mut x);
        assert!(car.hitch_ok(&x));
    }
}
