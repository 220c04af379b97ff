//! `cargo xtask study <sweep file>`: one study of docs/parameter-study.md,
//! which is one sweep file run twice through the release `dynoflux-bench
//! sweep`:
//! - first-solution mode on every seed of the file, with its time limit
//!   (sr and t_1), into `results/published/<name>/first-solution/`;
//! - anytime on the first `--anytime-runs` seeds with `--anytime-time-limit`
//!   (c), into `results/published/<name>/anytime/`.
//!
//! `<name>` is the file's `name`; the experiments are `<name>-first-solution`
//! and `<name>-anytime`, so that the two modes never share a records file.
//! Both runs resume from their records. When both are complete, the
//! trajectories they wrote are removed: a study keeps records only
//! (docs/parameter-study.md, "Records"). Then `cargo xtask report --docs
//! docs/parameter-study.md` makes its figure and tables.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

/// Options of `cargo xtask study`.
#[derive(clap::Args)]
pub struct StudyArgs {
    /// The sweep file (TOML), e.g. crates/dynoflux-bench/sweeps/delta.toml.
    file: PathBuf,
    /// Parallel runs (0 = all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Seeds of the anytime run: the first N of the file's.
    #[arg(long, default_value_t = 5)]
    anytime_runs: u64,
    /// Time limit of each anytime run [s].
    #[arg(long, default_value_t = 20.0)]
    anytime_time_limit: f64,
    /// Print the plans of both runs and exit without running.
    #[arg(long)]
    dry_run: bool,
}

/// The file's `name`, the study's folder under results/published/.
fn study_name(file: &Path) -> anyhow::Result<String> {
    let text = std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let table: toml::Table = text.parse().with_context(|| format!("{}: not TOML", file.display()))?;
    let name = table
        .get("name")
        .and_then(toml::Value::as_str)
        .with_context(|| format!("{}: key `name`: a sweep file names its study", file.display()))?;
    let safe = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    anyhow::ensure!(safe, "{}: key `name`: `{name}` is not a folder name (letters, digits, - and _)", file.display());
    Ok(name.to_owned())
}

/// The `dynoflux-bench sweep` arguments of the first-solution run and of the
/// anytime run; their folders are under `published` (results/published/).
fn argvs(args: &StudyArgs, name: &str, published: &Path) -> [Vec<OsString>; 2] {
    let common = |mode: &str| -> Vec<OsString> {
        let mut argv: Vec<OsString> = vec!["sweep".into(), args.file.clone().into()];
        argv.extend(["--experiment".into(), format!("{name}-{mode}").into()]);
        argv.extend(["--out".into(), published.join(name).join(mode).into()]);
        if let Some(jobs) = args.jobs {
            argv.extend(["--jobs".into(), jobs.to_string().into()]);
        }
        if args.dry_run {
            argv.push("--dry-run".into());
        }
        argv
    };
    let mut first = common("first-solution");
    first.push("--stop-at-first-solution".into());
    let mut anytime = common("anytime");
    anytime.extend(["--runs".into(), args.anytime_runs.to_string().into()]);
    anytime.extend(["--time-limit".into(), args.anytime_time_limit.to_string().into()]);
    [first, anytime]
}

/// Runs both modes, then removes their trajectories.
pub fn run(args: &StudyArgs) -> anyhow::Result<()> {
    let name = study_name(&args.file)?;
    let published = Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/published");
    for argv in argvs(args, &name, &published) {
        crate::bench::run_harness(argv)?;
    }
    if args.dry_run {
        return Ok(());
    }
    for mode in ["first-solution", "anytime"] {
        let dir = published.join(&name).join(mode).join("trajectories");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
        }
    }
    println!("results/published/{name}/: complete; now `cargo xtask report --docs docs/parameter-study.md`");
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        study: StudyArgs,
    }

    fn strings(argv: &[OsString]) -> Vec<String> {
        argv.iter().map(|a| a.to_string_lossy().into_owned()).collect()
    }

    #[test]
    fn the_two_runs_have_their_own_experiment_folder_mode_seeds_and_limit() {
        let cli = Cli::parse_from(["study", "sweeps/delta.toml", "--jobs", "2"]);
        let [first, anytime] = argvs(&cli.study, "sweep-delta", Path::new("results/published"));
        assert_eq!(
            strings(&first),
            [
                "sweep",
                "sweeps/delta.toml",
                "--experiment",
                "sweep-delta-first-solution",
                "--out",
                "results/published/sweep-delta/first-solution",
                "--jobs",
                "2",
                "--stop-at-first-solution"
            ]
        );
        assert_eq!(
            strings(&anytime)[2..],
            [
                "--experiment",
                "sweep-delta-anytime",
                "--out",
                "results/published/sweep-delta/anytime",
                "--jobs",
                "2",
                "--runs",
                "5",
                "--time-limit",
                "20"
            ]
        );
    }

    #[test]
    fn every_shipped_study_has_a_folder_name() {
        let sweeps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/dynoflux-bench/sweeps");
        for file in ["primitive_kind", "density", "density_rotor", "delta", "batch", "range_factor", "lambda"] {
            let name = study_name(&sweeps.join(format!("{file}.toml"))).unwrap();
            assert_eq!(name, format!("sweep-{}", file.replace('_', "-")));
        }
        let bad = std::env::temp_dir().join(format!("xtask-study-{}.toml", std::process::id()));
        std::fs::write(&bad, "name = \"../up\"\n").unwrap();
        let e = study_name(&bad).unwrap_err().to_string();
        std::fs::remove_file(&bad).unwrap();
        assert!(e.contains("key `name`") && e.contains("not a folder name"), "{e}");
    }
}
