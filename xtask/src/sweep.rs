//! `cargo xtask sweep <file>`: runs a sweep file (a profile with a `[grid]`,
//! e.g. crates/dynoflux-bench/sweeps/delta.toml) through the release
//! `dynoflux-bench sweep`; every record is tagged with its grid point, and
//! the long summary is printed at the end.

use std::ffi::OsString;
use std::path::PathBuf;

/// Options of `cargo xtask sweep`; unset overrides keep the file's values.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// The sweep file (TOML); the shipped ones are in crates/dynoflux-bench/sweeps/.
    file: PathBuf,
    #[command(flatten)]
    overrides: crate::bench::RunOverrides,
    /// Further `dynoflux-bench sweep` options after `--`, e.g. `-- --dry-run`.
    #[arg(last = true, value_name = "SWEEP_OPTIONS")]
    extra: Vec<String>,
}

/// Builds the harness and runs `dynoflux-bench sweep <file>`.
pub fn run(args: &SweepArgs) -> anyhow::Result<()> {
    let mut argv: Vec<OsString> = vec!["sweep".into(), args.file.clone().into()];
    args.overrides.push_to(&mut argv);
    argv.extend(args.extra.iter().map(OsString::from));
    crate::bench::run_harness(argv)
}
