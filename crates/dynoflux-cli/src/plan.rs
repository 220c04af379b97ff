//! `dynoflux plan`: one planner on one scenario.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, bail};
use dynoflux_planners::{MotionLibrary, Problem, Status, Termination, make_planner, planner_names};
use dynoflux_scenario::Scenario;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// Arguments of `plan`.
#[derive(clap::Args)]
pub(crate) struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// The planner (naive-db-rrt, st-db-rrt, st-gbrrt, kist, ist-db-rrt).
    #[arg(long, default_value = "st-db-rrt")]
    planner: String,
    /// Seed of the run's ChaCha8 generator.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Wall-clock limit [s].
    #[arg(long, default_value_t = 60.0)]
    time_limit: f64,
    /// Iteration limit (with it the run is reproducible bit for bit).
    #[arg(long)]
    iterations: Option<u64>,
    /// Stop at the first solution instead of improving until the limit.
    #[arg(long)]
    first: bool,
    /// Primitive set file (default: the shipped random set of the robot under --primitives-dir).
    #[arg(long)]
    primitives: Option<PathBuf>,
    /// Folder of the shipped primitive sets.
    #[arg(long, default_value = "primitives")]
    primitives_dir: PathBuf,
    /// Use only the first N primitives of the set (its spread order makes them a well-spread subset).
    #[arg(long)]
    primitive_count: Option<usize>,
    /// Planner parameter, NAME=VALUE (repeatable); `--list-params` shows them.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Print the planner's parameters (name, default, range, unit) and exit.
    #[arg(long)]
    list_params: bool,
    /// Where to write the best trajectory (JSON, `dynoflux verify` and `dynoflux render` read it).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Plans, prints the outcome and the counters, writes the best trajectory.
pub(crate) fn run(args: &Args) -> anyhow::Result<bool> {
    let mut planner = make_planner(&args.planner)
        .with_context(|| format!("--planner: choose one of {}", planner_names().join(", ")))?;
    if args.list_params {
        for s in planner.params().specs() {
            println!("{:<16} default {:<8} range [{}, {}] {:<16} {}", s.name, s.default, s.min, s.max, s.unit, s.doc);
        }
        return Ok(true);
    }
    for p in &args.params {
        let Some((name, value)) = p.split_once('=') else { bail!("--param `{p}`: expected NAME=VALUE") };
        let value: f64 = value.trim().parse().with_context(|| format!("--param `{p}`: not a number"))?;
        planner.set_param(name.trim(), value)?;
    }
    if !(args.time_limit > 0.0 && args.time_limit.is_finite()) {
        bail!("--time-limit must be a positive number of seconds, got {}", args.time_limit);
    }
    let scenario = Scenario::load(&args.scenario)?;
    let model = scenario.model();
    let path = match &args.primitives {
        Some(p) => p.clone(),
        None => MotionLibrary::default_path(&args.primitives_dir, scenario.robot()),
    };
    let library = MotionLibrary::load(&path, model, args.primitive_count)
        .with_context(|| format!("loading primitives {}", path.display()))?;
    let problem = Problem { scenario: &scenario, model, library: &library };
    let mut termination = Termination::time(Duration::from_secs_f64(args.time_limit));
    if let Some(n) = args.iterations {
        termination = termination.or_iterations(n);
    }
    if args.first {
        termination = termination.or_first_solution();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let outcome = planner.solve(&problem, &termination, &mut rng);

    println!("scenario:   {} ({})", scenario.name(), args.scenario.display());
    println!("planner:    {} [{}]", planner.name(), planner.params());
    println!("primitives: {} ({} used)", path.display(), library.set.len());
    println!("seed:       {}", args.seed);
    println!("status:     {:?}", outcome.status());
    match (outcome.time_to_first(), outcome.first_cost(), outcome.best_cost()) {
        (Some(t1), Some(c1), Some(c)) => {
            println!("t_1:        {t1:.3} s (first cost {c1:.2} s)");
            println!("cost:       {c:.2} s ({} solutions)", outcome.solutions().len());
        }
        _ => println!("t_1:        -"),
    }
    let s = outcome.stats();
    println!(
        "stats:      iterations {} | nodes {} fwd / {} rev | collision checks {} | primitive applications {} | rollouts {} | DDP {} calls, {} iterations | checker rejections {} | search {:.3} s, optimization {:.3} s",
        s.iterations,
        s.forward_nodes,
        s.reverse_nodes,
        s.collision_checks,
        s.primitive_applications,
        s.rollouts,
        s.ddp_calls,
        s.ddp_iterations,
        s.checker_rejections,
        s.search_time,
        s.optimization_time
    );
    if let (Some(out), Some(best)) = (&args.output, outcome.best()) {
        let mut traj = best.to_trajectory(scenario.robot());
        traj.provenance.planner = planner.name().to_owned();
        traj.provenance.seed = Some(args.seed);
        traj.provenance.scenario = scenario.name().to_owned();
        traj.provenance.scenario_hash = scenario.source_hash().to_owned();
        traj.provenance.notes = format!("{}; primitives {}", planner.params(), display_path(&path));
        traj.save(out)?;
        println!("trajectory: {}", out.display());
    }
    Ok(outcome.status() == Status::Solved)
}

fn display_path(p: &Path) -> String {
    p.display().to_string()
}
