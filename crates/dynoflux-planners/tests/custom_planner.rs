//! A planner written outside the crate with its public API only (what the
//! README's "Adding a planner" describes): typed parameters declared with
//! `parameters!`, a `Strategy` with a search phase and an anytime phase,
//! driven by the crate's loop; every solution goes through
//! `PlanningContext::accept`.

use dynoflux_planners::params::ParamSpec;
use dynoflux_planners::{
    Flow, MotionLibrary, ParamError, Planner, PlanningContext, Problem, Refusal, Status, Strategy, StrategyPlanner,
    Termination,
};
use dynoflux_primitives::generator::random::{RandomParams, generate_random_set};
use dynoflux_scenario::{Scenario, check};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

dynoflux_planners::parameters! {
    /// The parameters of the straight-line planner.
    pub struct StraightParams {
        /// Fraction of the top speed of the first drive.
        speed: f64 = ParamSpec::new("1", 0.5, 0.1, 1.0),
    }
}

/// Drives straight ahead, one step per search iteration, until the goal is
/// within tolerance; then, in the anytime phase, offers a few candidates.
struct Straight {
    speed: f64,
    x: Vec<f64>,
    controls: Vec<f64>,
    searched: u64,
    improved: u64,
    /// What `accept` answered in the anytime phase.
    answers: Vec<bool>,
}

/// The controls of a straight drive from the start at `fraction` of the top
/// speed, just long enough to enter the goal region.
fn drive(ctx: &PlanningContext<'_>, fraction: f64) -> Vec<f64> {
    let model = ctx.model();
    let v = fraction * model.control_upper()[0];
    let gap = model.distance(ctx.start(), ctx.goal()) - ctx.goal_tolerance();
    let steps = (gap / (v * model.dt())).ceil() as usize + 1;
    [v, 0.0].repeat(steps)
}

impl Strategy for Straight {
    const NAME: &'static str = "straight";
    type Params = StraightParams;

    fn init(params: &StraightParams, ctx: &mut PlanningContext<'_>, _rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let x = ctx.start().to_vec();
        Ok(Straight { speed: params.speed, x, controls: Vec::new(), searched: 0, improved: 0, answers: Vec::new() })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, _rng: &mut ChaCha8Rng) -> Flow {
        self.searched += 1;
        let model = ctx.model();
        let u = [self.speed * model.control_upper()[0], 0.0];
        let mut next = vec![0.0; model.nx()];
        model.step(&self.x, &u, &mut next);
        self.x = next;
        self.controls.extend_from_slice(&u);
        ctx.stats_mut().collision_checks += 1;
        if model.distance(&self.x, ctx.goal()) <= ctx.goal_tolerance() {
            assert!(ctx.accept(&self.controls).is_some(), "the first drive is a solution");
        }
        Flow::Continue
    }

    fn improve(&mut self, ctx: &mut PlanningContext<'_>, _rng: &mut ChaCha8Rng) -> Flow {
        self.improved += 1;
        let candidate = match self.improved {
            // Too short to reach the goal region: dropped, not a checker rejection.
            1 => self.controls[..4].to_vec(),
            // Twice the top speed: reaches the goal, but the checker refuses the controls.
            2 => drive(ctx, 2.0),
            // The best solution again: checked, but no improvement.
            3 => ctx.best().unwrap().controls().to_vec(),
            // Full speed: cheaper, accepted.
            4 => drive(ctx, 1.0),
            _ => return Flow::Done,
        };
        self.answers.push(ctx.accept(&candidate).is_some());
        Flow::Continue
    }
}

const LINE: &str = "name = \"test/line\"\ndescription = \"drive straight\"\nrobot = \"unicycle1\"\n\
                    start = [1.0, 1.0, 0.0]\ngoal = [3.02, 1.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [4.0, 2.0]\n";

fn run(toml: &str, termination: &Termination) -> (dynoflux_planners::Outcome, Option<Straight>, Scenario) {
    let sc = Scenario::from_toml_str(toml, "line.toml").unwrap_or_else(|e| panic!("{e}"));
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(sc.robot()), 1, 10).unwrap();
    let library = MotionLibrary::new(set, sc.model()).unwrap();
    let problem = Problem { scenario: &sc, model: sc.model(), library: &library };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (outcome, strategy) = StrategyPlanner::<Straight>::default().run(&problem, termination, &mut rng);
    (outcome, strategy, sc)
}

#[test]
fn the_anytime_phase_runs_after_the_first_solution_and_accept_keeps_only_checked_improvements() {
    let (out, straight, sc) = run(LINE, &Termination::iterations(1000));
    let straight = straight.expect("a valid problem is searched");
    assert_eq!(out.status(), Status::Solved);
    // 1.72 m at 0.25 m/s in 0.1 s steps; then four candidates and the end of the anytime phase.
    assert_eq!(straight.searched, 69);
    assert_eq!(straight.improved, 5);
    assert_eq!(out.stats().iterations, 69 + 5, "Flow::Done ends the run before the iteration limit");
    assert_eq!(straight.answers, [false, false, false, true]);
    assert_eq!(out.stats().checker_rejections, 1, "only the over-speed drive reached the checker and failed");
    let costs: Vec<f64> = out.solutions().iter().map(|s| s.cost()).collect();
    assert_eq!(costs.len(), 2);
    assert!((costs[0] - 6.9).abs() < 1e-9 && (costs[1] - 3.5).abs() < 1e-9, "{costs:?}");
    assert_eq!(out.trace().len(), 2);
    assert_eq!(out.best_cost(), Some(costs[1]));
    for s in out.solutions() {
        assert!(check(&sc, &s.to_trajectory(sc.robot())).is_valid());
        assert_eq!(s.steps() * 2, s.controls().len());
        assert_eq!(s.states().len(), (s.steps() + 1) * 3);
    }
}

#[test]
fn a_run_that_stops_at_its_first_solution_has_no_anytime_phase() {
    let (out, straight, _) = run(LINE, &Termination::iterations(1000).or_first_solution());
    let straight = straight.unwrap();
    assert_eq!((straight.searched, straight.improved), (69, 0));
    assert_eq!(out.solutions().len(), 1);
}

/// A strategy that refuses every problem it is given.
struct Refuses;

impl Strategy for Refuses {
    const NAME: &'static str = "refuses";
    type Params = StraightParams;

    fn init(_: &StraightParams, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        Err(Refusal::InvalidGoal)
    }

    fn search(&mut self, _: &mut PlanningContext<'_>, _: &mut ChaCha8Rng) -> Flow {
        unreachable!("a refused problem is not searched")
    }
}

#[test]
fn a_refused_problem_is_not_searched() {
    let sc = Scenario::from_toml_str(LINE, "line.toml").unwrap();
    let set = generate_random_set(sc.model(), &RandomParams::for_robot(sc.robot()), 1, 10).unwrap();
    let library = MotionLibrary::new(set, sc.model()).unwrap();
    let problem = Problem { scenario: &sc, model: sc.model(), library: &library };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let out = StrategyPlanner::<Refuses>::default().solve(&problem, &Termination::iterations(10), &mut rng);
    assert_eq!(out.status(), Status::InvalidGoal);
    assert!(out.solutions().is_empty() && out.trace().is_empty());
    assert_eq!(out.stats().iterations, 0);
}

#[test]
fn parameters_are_typed_in_code_and_checked_by_name_at_the_boundary() {
    let mut planner = StrategyPlanner::<Straight>::new(StraightParams { speed: 0.8 }).unwrap();
    assert_eq!(planner.typed_params().speed, 0.8);
    assert!(StrategyPlanner::<Straight>::new(StraightParams { speed: 3.0 }).is_err());
    planner.set_param("speed", 0.3).unwrap();
    assert_eq!(planner.params().get("speed"), Some(0.3));
    assert_eq!(planner.params().to_string(), "speed=0.3");
    let unknown = planner.set_param("sped", 0.3).unwrap_err();
    assert_eq!(unknown.to_string(), "planner `straight` has no parameter `sped` (known: speed)");
    assert!(matches!(planner.set_param("speed", 1.5), Err(ParamError::OutOfRange { name: "speed", .. })));
    let spec = &planner.params().specs()[0];
    assert_eq!((spec.unit, spec.default, spec.doc), ("1", 0.5, "Fraction of the top speed of the first drive."));
    assert_eq!(planner.name(), "straight");
}
