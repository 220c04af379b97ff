//! `dynoflux verify`: the independent checker on a trajectory file.

use std::path::PathBuf;

use dynoflux_scenario::{Scenario, check};

use crate::trajectory_file;

/// Arguments of `verify`.
#[derive(clap::Args)]
pub(crate) struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// The trajectory (JSON, or a Dynobench solution .yaml / .yml).
    trajectory: PathBuf,
}

/// Prints every measure and the verdict; succeeds only for a valid trajectory.
pub(crate) fn run(args: &Args) -> anyhow::Result<bool> {
    let scenario = Scenario::load(&args.scenario)?;
    let trajectory = trajectory_file::load(&args.trajectory, scenario.robot())?;
    let report = check(&scenario, &trajectory);
    println!("scenario: {} ({})", scenario.name(), args.scenario.display());
    println!("trajectory: {} (cost {} s)", args.trajectory.display(), trajectory.cost);
    println!("{report}");
    Ok(report.is_valid())
}
