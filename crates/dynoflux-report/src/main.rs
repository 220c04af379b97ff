//! `dynoflux-report`: turns benchmark run records into Table II (Markdown on
//! the terminal, LaTeX, CSV), plots, trajectory pictures, sweep and
//! comparison views and one offline HTML page. `cargo xtask report` runs it.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Parser;
use dynoflux_report::{ContenderSpec, Goals, ReportOptions, TableStyle, build_report, load_records};

/// Aggregate run records (dynoflux-run/1 JSON Lines) into a report.
///
/// Prints Table II (per scenario and planner config: mean cost c and mean
/// time to first solution t_1 over the successful runs, success rate sr with
/// successes/runs; best values bold) and writes into the output folder:
/// report.html (everything, opens offline), report.md, table2.md, table2.tex,
/// summary.csv, plots/*.svg (cost and success over time per instance),
/// pictures/*.svg (best solution per instance and config), sweeps/*.svg (when
/// records carry tags), vs_paper.md and vs_paper.csv (our cells beside the
/// paper's Table II). Records with the same run_id keep the last one; a
/// cut-off last line is skipped with a warning. With --ompl-db, also writes
/// the runs as an SQLite database in the schema of OMPL's benchmark
/// databases (for Planner Arena).
#[derive(Parser)]
#[command(name = "dynoflux-report", version)]
struct Args {
    /// Record files (JSON Lines); shards and experiments are merged in this order.
    #[arg(required_unless_present = "docs", value_name = "RECORDS")]
    records: Vec<PathBuf>,
    /// Instead of a report: rewrite the generated tables of this Markdown
    /// file (blocks `<!-- generated: VIEW RECORDS... -->` ... `<!-- end
    /// generated -->`, records relative to the current folder) from their
    /// committed records, and write the figures of its `study=` blocks to
    /// `figures/` beside it.
    #[arg(long, value_name = "MARKDOWN")]
    docs: Option<PathBuf>,
    /// Output folder [default: `report` beside the first record file].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Baseline record files: adds t_1 and c ratios (new/old) and sr differences against them.
    #[arg(long, num_args = 1.., value_name = "RECORDS")]
    compare: Vec<PathBuf>,
    /// Digits after the decimal point in the tables.
    #[arg(long, default_value_t = 2)]
    decimals: usize,
    /// Config labels to show first, in this order (comma separated); the rest follow by name.
    #[arg(long, value_delimiter = ',', value_name = "CONFIGS")]
    configs: Vec<String>,
    /// Do not draw trajectory pictures.
    #[arg(long)]
    no_pictures: bool,
    /// Title of the HTML page and report.md.
    #[arg(long, default_value = "DynoFluxBench report")]
    title: String,
    /// The config of the contender view (against the lowest mean c of all others and the bound T_lb).
    #[arg(long, default_value = "ist-db-rrt", value_name = "CONFIG")]
    contender: String,
    /// The config whose median t_1 bounds the contender's (at most 1.5 x).
    #[arg(long, default_value = "st-db-rrt", value_name = "CONFIG")]
    contender_reference: String,
    /// Also write the runs as an OMPL benchmark database (SQLite) to this file, for Planner Arena.
    #[arg(long, value_name = "FILE")]
    ompl_db: Option<PathBuf>,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    if let Some(doc) = &args.docs {
        let text = std::fs::read_to_string(doc).with_context(|| format!("reading {}", doc.display()))?;
        let (new, figures) =
            dynoflux_report::docs::regenerate_with_figures(&text, Path::new("."), &doc.display().to_string())?;
        // Figures first: a document never names a figure that is not written.
        for figure in &figures {
            if std::fs::read_to_string(&figure.path).ok().as_deref() != Some(figure.svg.as_str()) {
                if let Some(folder) = figure.path.parent() {
                    std::fs::create_dir_all(folder).with_context(|| format!("creating {}", folder.display()))?;
                }
                dynoflux_records::write_atomic(&figure.path, figure.svg.as_bytes())
                    .with_context(|| format!("writing {}", figure.path.display()))?;
                println!("{}: figure regenerated", figure.path.display());
            }
        }
        if new == text {
            println!("{}: up to date", doc.display());
        } else {
            dynoflux_records::write_atomic(doc, new.as_bytes())
                .with_context(|| format!("writing {}", doc.display()))?;
            println!("{}: tables regenerated", doc.display());
        }
        return Ok(());
    }
    let records = load_records(&args.records)?;
    let baseline = if args.compare.is_empty() { None } else { Some(load_records(&args.compare)?) };
    let options = ReportOptions {
        style: TableStyle { decimals: args.decimals },
        config_order: args.configs,
        pictures: !args.no_pictures,
        title: args.title,
        contender: ContenderSpec {
            contender: args.contender,
            reference: args.contender_reference,
            goals: Goals::default(),
        },
    };
    let report = build_report(records, baseline, &options)?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}");
    }
    print!("{}", report.table2_markdown());
    if let Some(comparison) = report.comparison_markdown() {
        println!("\nComparison (new = {}, old = {}):\n", args.records[0].display(), args.compare[0].display());
        print!("{comparison}");
    }
    let out = args.out.unwrap_or_else(|| {
        args.records[0].parent().map_or_else(|| PathBuf::from("report"), |folder| folder.join("report"))
    });
    let written = report.write(&out).with_context(|| format!("writing the report into {}", out.display()))?;
    println!("\nwrote {} files into {} (open {})", written.len(), out.display(), out.join("report.html").display());
    if let Some(db) = &args.ompl_db {
        let counts = dynoflux_report::ompl::write_ompl_db(&report.records, db)
            .with_context(|| format!("writing the OMPL database {}", db.display()))?;
        println!(
            "wrote {} ({} experiments, {} planner configs, {} runs, {} progress rows)",
            db.display(),
            counts.experiments,
            counts.planner_configs,
            counts.runs,
            counts.progress
        );
    }
    Ok(())
}
