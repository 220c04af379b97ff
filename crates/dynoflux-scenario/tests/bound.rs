//! The arrival-time lower bound: tight where nothing is in the way, certain
//! about a closed gate, and never above the arrival time of a trajectory the
//! checker accepts (random worlds with moving obstacles, random rollouts).

use dynoflux_dynamics::RobotKind;
use dynoflux_dynamics::random::uniform;
use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};
use dynoflux_scenario::{Scenario, Trajectory, check};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test.toml").unwrap()
}

fn empty(robot: &str, start: &str, goal: &str, max: [f64; 2]) -> Scenario {
    scenario(&format!(
        "name = \"t/empty\"\ndescription = \"d\"\nrobot = \"{robot}\"\nstart = {start}\ngoal = {goal}\n\
         [world]\nmin = [0.0, 0.0]\nmax = [{}, {}]\n",
        max[0], max[1]
    ))
}

#[test]
fn in_empty_worlds_the_bound_is_the_distance_at_top_speed_within_one_slab() {
    let cases = [
        empty("unicycle1", "[1.0, 1.0, 0.0]", "[7.0, 5.0, 1.5]", [8.0, 6.0]),
        empty("unicycle2", "[1.0, 1.0, 0.0, 0.0, 0.0]", "[7.5, 4.0, 0.0, 0.0, 0.0]", [9.0, 6.0]),
        empty("car_with_trailer", "[1.0, 1.0, 0.0, 0.0]", "[6.0, 3.0, 0.0, 0.0]", [8.0, 5.0]),
    ];
    for s in &cases {
        let b = arrival_lower_bound(s, &BoundOptions::default());
        let (p, g) = (s.start(), s.goal());
        // Goal tolerance 0.3 on d_Q (position weight 1), start tolerance 0.01.
        let exact = ((p[0] - g[0]).hypot(p[1] - g[1]) - 0.3 - 0.01) / 0.5;
        assert!(b.reached, "{}", s.robot());
        assert!(b.t_lb <= exact + s.model().dt() + 1e-9, "{}: {} above {exact}", s.robot(), b.t_lb);
        assert!(b.t_lb >= exact - b.slab, "{}: {} more than a slab ({}) below {exact}", s.robot(), b.t_lb, b.slab);
    }
    // The rotor: 4 m/s per axis, so the Chebyshev distance counts.
    let rotor = empty("planar_rotor", "[1.0, 1.0, 0.0, 0.0, 0.0, 0.0]", "[5.0, 3.0, 0.0, 0.0, 0.0, 0.0]", [6.0, 4.0]);
    let b = arrival_lower_bound(&rotor, &BoundOptions::default());
    let model = rotor.model();
    let mut shifted = rotor.goal().to_vec();
    shifted[0] += 1.0;
    let w = model.distance(rotor.goal(), &shifted);
    let exact = (4.0 - (0.3 + 0.01) / w) / 4.0;
    assert!(b.reached && b.t_lb <= exact + model.dt() + 1e-9 && b.t_lb >= exact - b.slab, "rotor {b:?} vs {exact}");
}

/// A corridor closed by a gate that slides away at t = 20 s.
fn gated_corridor(open_at: f64) -> Scenario {
    scenario(&format!(
        r#"
        name = "t/gate"
        description = "a corridor closed by a gate until t = {open_at}"
        robot = "unicycle1"
        start = [0.5, 1.0, 0.0]
        goal = [5.5, 1.0, 0.0]
        [world]
        min = [0.0, 0.0]
        max = [6.0, 2.0]
        [[obstacles]]
        shape = {{ box = [6.0, 0.4] }}
        pose = [3.0, -0.2, 0.0]
        [[obstacles]]
        shape = {{ box = [6.0, 0.4] }}
        pose = [3.0, 2.2, 0.0]
        [[obstacles]]
        shape = {{ box = [0.3, 2.6] }}
        motion = {{ waypoints = {{ times = [{open_at}, {end}], poses = [[3.0, 1.0, 0.0], [3.0, 4.0, 0.0]] }} }}
        "#,
        end = open_at + 3.0
    ))
}

#[test]
fn a_gate_closed_until_20_s_gives_a_bound_of_at_least_20_s() {
    let s = gated_corridor(20.0);
    let b = arrival_lower_bound(&s, &BoundOptions::default());
    assert!(b.reached);
    assert!(b.t_lb >= 20.0, "{b:?}");
    // And without the gate the bound is the free drive.
    let open = arrival_lower_bound(&s, &BoundOptions { static_only: true, ..BoundOptions::default() });
    assert!(open.t_lb < 10.0, "{open:?}");
    // The gate needs time to slide clear of the corridor (1 m at 1 m/s).
    assert!(b.t_lb > 20.5, "{b:?}");
}

#[test]
fn an_unreachable_goal_gives_the_horizon_or_infinity() {
    // A wall across the whole world.
    let s = scenario(
        r#"
        name = "t/wall"
        description = "d"
        robot = "unicycle1"
        start = [0.5, 1.0, 0.0]
        goal = [5.5, 1.0, 0.0]
        [world]
        min = [0.0, 0.0]
        max = [6.0, 2.0]
        [[obstacles]]
        shape = { box = [0.4, 3.0] }
        pose = [3.0, 1.0, 0.0]
        "#,
    );
    let b = arrival_lower_bound(&s, &BoundOptions { horizon: 30.0, ..BoundOptions::default() });
    assert!(!b.reached);
    assert!(b.t_lb >= 30.0, "{b:?}");
}

/// A random world around a random rollout: moving obstacles of every kind
/// near the path. Returns the scenario text (goal = the rollout's last state)
/// if the rollout is collision-free in it.
fn random_case(rng: &mut ChaCha8Rng, robot: RobotKind) -> Option<(Scenario, Trajectory)> {
    let model = robot.model();
    let nx = model.nx();
    let mut x = vec![0.0; nx];
    x[0] = 1.0;
    x[1] = 2.0;
    let mut states = vec![x.clone()];
    let mut controls = Vec::new();
    let steps = match robot {
        RobotKind::PlanarRotor => 150,
        _ => 60,
    };
    let (lo, hi) = (model.control_lower().to_vec(), model.control_upper().to_vec());
    let mut u = model.neutral_control().to_vec();
    let mut next = vec![0.0; nx];
    for k in 0..steps {
        if k % 10 == 0 {
            // Mostly forward at speed with gentle turns, so that the rollout
            // makes progress and the bound has something to be tight about.
            u = match robot {
                RobotKind::Unicycle1 | RobotKind::CarWithTrailer => {
                    vec![uniform(rng, 0.8 * hi[0], hi[0]), uniform(rng, 0.3 * lo[1], 0.3 * hi[1])]
                }
                RobotKind::Unicycle2 => vec![uniform(rng, 0.0, hi[0]), uniform(rng, 0.2 * lo[1], 0.2 * hi[1])],
                // Near hover: the rotor drifts and tilts but stays airborne.
                RobotKind::PlanarRotor => vec![uniform(rng, 0.9, 1.2), uniform(rng, 0.9, 1.2)],
            };
        }
        model.step(&x, &u, &mut next);
        x.clone_from(&next);
        states.push(x.clone());
        controls.push(u.clone());
    }
    let goal = states.last().unwrap();
    let mut obstacles = String::new();
    for i in 0..4 {
        let (cx, cy) = (uniform(rng, 0.0, 4.0), uniform(rng, 0.0, 4.0));
        let motion = match i % 4 {
            0 => format!(
                "motion = {{ linear = {{ velocity = [{:.3}, {:.3}] }} }}",
                uniform(rng, -0.8, 0.8),
                uniform(rng, -0.8, 0.8)
            ),
            1 => format!(
                "motion = {{ rotate = {{ pivot = [{:.3}, {:.3}], omega = {:.3} }} }}",
                cx + 0.3,
                cy,
                uniform(rng, -1.0, 1.0)
            ),
            2 => format!(
                "motion = {{ sine = {{ axis = [1.0, 0.3], amplitude = {:.3}, period = {:.3} }} }}",
                uniform(rng, 0.2, 1.0),
                uniform(rng, 2.0, 6.0)
            ),
            _ => String::new(),
        };
        obstacles.push_str(&format!(
            "[[obstacles]]\nshape = {{ box = [{:.3}, {:.3}] }}\npose = [{cx:.3}, {cy:.3}, {:.3}]\n{motion}\n",
            uniform(rng, 0.2, 1.2),
            uniform(rng, 0.1, 0.6),
            uniform(rng, -3.0, 3.0)
        ));
    }
    let fmt = |v: &[f64]| format!("[{}]", v.iter().map(|a| format!("{a:?}")).collect::<Vec<_>>().join(", "));
    let text = format!(
        "name = \"t/random\"\ndescription = \"d\"\nrobot = \"{}\"\nstart = {}\ngoal = {}\n\
         [world]\nmin = [-2.0, -2.0]\nmax = [6.0, 6.0]\n{obstacles}",
        robot.name(),
        fmt(&states[0]),
        fmt(goal)
    );
    let s = Scenario::from_toml_str(&text, "random.toml").ok()?;
    let traj = Trajectory::new(robot, states, controls);
    check(&s, &traj).is_valid().then_some((s, traj))
}

#[test]
fn the_bound_never_exceeds_the_duration_of_a_checked_rollout() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut checked = 0;
    let mut tight = 0;
    let mut positive = 0;
    for robot in RobotKind::ALL {
        let mut found = 0;
        for _ in 0..400 {
            if found == 12 {
                break;
            }
            let Some((s, traj)) = random_case(&mut rng, robot) else { continue };
            found += 1;
            let duration = traj.cost;
            let b = arrival_lower_bound(&s, &BoundOptions::default());
            assert!(
                b.t_lb <= duration + 1e-9,
                "{robot}: bound {} above a checked rollout of {duration} s: {b:?}",
                b.t_lb
            );
            if robot != RobotKind::PlanarRotor && b.t_lb >= 0.5 * duration {
                tight += 1;
            }
            if b.t_lb > 0.0 {
                positive += 1;
            }
            checked += 1;
        }
        assert!(found >= 6, "{robot}: only {found} collision-free random cases");
    }
    // The property is not vacuous: nearly every bound is positive (a rotor
    // that ends within its goal radius of the start has a zero bound), and for the
    // ground robots (which drive at nearly top speed here) most reach half
    // the duration. The rotor's relaxation ignores its acceleration limits,
    // so its bounds are far below its durations.
    assert!(positive * 10 >= checked * 9, "{positive} of {checked} bounds are positive");
    println!("{checked} cases, {positive} positive bounds, {tight} ground-robot bounds at half the duration or more");
    assert!(tight * 4 >= checked * 2, "{tight} of {checked} ground-robot bounds reach half the duration");
}
