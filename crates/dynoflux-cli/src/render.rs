//! `dynoflux render`: a scenario (and a trajectory) at a few times as SVG.

use std::path::PathBuf;

use anyhow::Context as _;
use dynoflux_scenario::{Scenario, render_svg};

use crate::trajectory_file;

/// Arguments of `render`.
#[derive(clap::Args)]
pub(crate) struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// A trajectory to draw (JSON, or a Dynobench solution .yaml).
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Panel times [s], comma-separated (default: 4 times over [0, T], T = the
    /// trajectory's duration or 20 s).
    #[arg(long, value_delimiter = ',', value_parser = finite)]
    times: Vec<f64>,
    /// Where to write the SVG.
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn run(args: &Args) -> anyhow::Result<bool> {
    let scenario = Scenario::load(&args.scenario)?;
    let trajectory = match &args.trajectory {
        Some(p) => Some(trajectory_file::load(p, scenario.robot())?),
        None => None,
    };
    if let Some(t) = &trajectory
        && t.robot != scenario.robot()
    {
        anyhow::bail!("the trajectory is for {}, the scenario for {}", t.robot, scenario.robot());
    }
    let svg = render_svg(&scenario, trajectory.as_ref(), &args.times);
    std::fs::write(&args.output, svg).with_context(|| format!("{}: cannot write", args.output.display()))?;
    println!("wrote {}", args.output.display());
    Ok(true)
}

/// A finite number (clap value parser).
fn finite(s: &str) -> Result<f64, String> {
    let x: f64 = s.trim().parse().map_err(|e| format!("not a number: {e}"))?;
    if x.is_finite() { Ok(x) } else { Err(format!("must be finite, got {x}")) }
}
