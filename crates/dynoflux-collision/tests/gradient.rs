//! The signed-distance gradient against central finite differences, for
//! every robot model, away from non-smooth points.

mod common;

use dynoflux_collision::World;
use dynoflux_dynamics::RobotKind;
use dynoflux_dynamics::random::uniform;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const H: f64 = 1e-6;

fn random_world(rng: &mut ChaCha8Rng) -> World {
    let obstacles = (0..12).map(|i| common::random_obstacle(rng, i % 5, [0.0, 0.0], [6.0, 6.0])).collect();
    World::new([0.0, 0.0], [6.0, 6.0], obstacles).unwrap()
}

#[test]
fn gradient_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for kind in RobotKind::ALL {
        let model = kind.model();
        let nx = model.nx();
        let (mut tested, mut skipped, mut penetrating) = (0, 0, 0);
        for case in 0..600 {
            let world = random_world(&mut rng);
            let mut x = vec![0.0; nx];
            model.sample_state(&mut rng, [0.5, 0.5], [5.5, 5.5], &mut x);
            let t = uniform(&mut rng, 0.0, 10.0);
            let p = world.signed_distance(model.as_ref(), &x, t, f64::INFINITY);
            let Some(obstacle) = p.obstacle else { continue };
            // Central differences, and a smoothness check: the closest obstacle
            // stays the same and the one-sided slopes agree (no kink in between).
            let mut smooth = true;
            let mut fd = vec![0.0; nx];
            for j in 0..nx {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[j] += H;
                xm[j] -= H;
                let dp = world.signed_distance(model.as_ref(), &xp, t, f64::INFINITY);
                let dm = world.signed_distance(model.as_ref(), &xm, t, f64::INFINITY);
                let forward = (dp.distance - p.distance) / H;
                let backward = (p.distance - dm.distance) / H;
                if dp.obstacle != Some(obstacle) || dm.obstacle != Some(obstacle) || (forward - backward).abs() > 1e-4 {
                    smooth = false;
                }
                fd[j] = (dp.distance - dm.distance) / (2.0 * H);
            }
            if !smooth {
                skipped += 1;
                continue;
            }
            tested += 1;
            if p.distance < 0.0 {
                penetrating += 1;
            }
            for (j, (analytic, numeric)) in p.gradient.iter().zip(&fd).enumerate() {
                assert!(
                    (analytic - numeric).abs() < 1e-5,
                    "{kind} case {case}: d/dx[{j}] analytic {analytic} vs finite difference {numeric} (distance {})",
                    p.distance
                );
            }
            for g in &p.gradient[nx..] {
                assert_eq!(*g, 0.0);
            }
        }
        // Kinks are rare in random configurations; most cases must really be tested,
        // in both regimes.
        assert!(tested >= 550, "{kind}: tested {tested}, skipped {skipped}");
        assert!(penetrating >= 30 && tested - penetrating >= 30, "{kind}: {penetrating} of {tested} penetrating");
    }
}

#[test]
fn gradient_is_zero_without_a_close_obstacle() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let world = random_world(&mut rng);
    let model = RobotKind::Unicycle1.model();
    let p = world.signed_distance(model.as_ref(), &[3.0, 3.0, 0.0], 1.0, -100.0);
    assert_eq!((p.distance, p.obstacle, p.gradient), (-100.0, None, [0.0; 6]));
}
