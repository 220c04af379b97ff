//! `cargo xtask report`: builds the report by running the `dynoflux-report`
//! binary (crates/dynoflux-report) with the same arguments, in the dev
//! profile. xtask itself does not link polars, so that every other
//! `cargo xtask` command stays quick to build.

use std::ffi::OsString;
use std::path::Path;
use std::process::Command;

use anyhow::Context as _;

/// The arguments, passed through unchanged.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// Record files and options of dynoflux-report, e.g.
    /// `results/quick/records.jsonl --out report --compare old/records.jsonl`.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0.., value_name = "ARGS")]
    pub args: Vec<String>,
}

/// Runs `cargo run -q -p dynoflux-report -- <args>` from the workspace of
/// this xtask, in the caller's current folder (so relative paths keep their meaning).
pub fn run(args: &ReportArgs) -> anyhow::Result<()> {
    eprintln!("cargo xtask report: running dynoflux-report (its first build compiles polars: a few minutes)");
    let mut command = report_command(&args.args);
    let status = command.status().context("could not start cargo to run dynoflux-report")?;
    if !status.success() {
        anyhow::bail!("dynoflux-report failed ({status})");
    }
    Ok(())
}

/// The cargo command line that runs the report binary with `args`.
fn report_command(args: &[String]) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| OsString::from("cargo"));
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("Cargo.toml");
    let mut command = Command::new(cargo);
    command.args(["run", "-q", "--manifest-path"]).arg(manifest).args(["-p", "dynoflux-report", "--"]).args(args);
    command
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_the_arguments_through_to_the_report_binary() {
        let args = ["a.jsonl".to_owned(), "--compare".to_owned(), "b.jsonl".to_owned(), "--help".to_owned()];
        let command = report_command(&args);
        let got: Vec<String> = command.get_args().map(|a| a.to_string_lossy().into_owned()).collect();
        assert_eq!(got[..3], ["run", "-q", "--manifest-path"]);
        assert!(got[3].ends_with("Cargo.toml"), "{}", got[3]);
        assert!(Path::new(&got[3]).is_file(), "{}", got[3]);
        assert_eq!(got[4..], ["-p", "dynoflux-report", "--", "a.jsonl", "--compare", "b.jsonl", "--help"]);
    }
}
