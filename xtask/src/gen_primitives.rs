//! `cargo xtask gen-primitives`: generates the motion-primitive sets under
//! `primitives/<robot>/<kind>_<count>.dfp`, or prints their statistics.
//!
//! Draws run in parallel on `--jobs` threads (default: all cores); every draw
//! has its own random stream derived from the master seed and its index, so
//! the file does not depend on the number of threads. Files are written
//! atomically (temporary file, then rename).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::generator::time_optimal::{collect_pieces, draw_budget};
use dynoflux_primitives::generator::{Generator, TimeOptimalParams, random_primitive, time_optimal_draw};
use dynoflux_primitives::{
    GeneratorKind, Origin, Primitive, PrimitiveSet, RandomParams, SetStats, default_count, default_seed, set_path,
};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

/// Options of `gen-primitives`.
#[derive(Args, Debug)]
pub struct GenPrimitivesArgs {
    /// Robot(s) to generate for (our names or Dynobench ids); default: all four.
    #[arg(long = "robot")]
    robots: Vec<RobotKind>,
    /// Generator kind(s): random, time-optimal; default: both.
    #[arg(long = "kind")]
    kinds: Vec<GeneratorKind>,
    /// Number of primitives per set; default: 1000 (3000 for the planar rotor).
    #[arg(long)]
    count: Option<usize>,
    /// Master seed; default: the recorded seed of each shipped set.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads; default: all cores.
    #[arg(long)]
    jobs: Option<usize>,
    /// Output root folder; default: `primitives/` in the repository.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the statistics of these files instead of generating.
    #[arg(long = "stats", value_name = "FILE", num_args = 1..)]
    stats: Vec<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: GenPrimitivesArgs) -> Result<()> {
    if !args.stats.is_empty() {
        for path in &args.stats {
            print_stats(path)?;
        }
        return Ok(());
    }
    let robots = if args.robots.is_empty() { RobotKind::ALL.to_vec() } else { args.robots.clone() };
    let kinds = if args.kinds.is_empty() {
        vec![GeneratorKind::Random, GeneratorKind::TimeOptimal]
    } else {
        args.kinds.clone()
    };
    let out = args.out.clone().unwrap_or_else(|| repo_root().join("primitives"));
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(j) = args.jobs {
        builder = builder.num_threads(j.max(1));
    }
    let pool = builder.build().context("building the thread pool")?;
    let total = Instant::now();
    for &robot in &robots {
        for &kind in &kinds {
            let count = args.count.unwrap_or_else(|| default_count(robot));
            let seed = args.seed.unwrap_or_else(|| default_seed(robot, kind));
            let start = Instant::now();
            let set = pool.install(|| generate(robot, kind, count, seed))?;
            let path = set_path(&out, robot, kind, count);
            set.save_atomic(&path).with_context(|| format!("writing {}", path.display()))?;
            let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            println!(
                "{}: {} {} primitives, seed {seed}, {bytes} bytes, {:.1} s",
                path.display(),
                count,
                kind,
                start.elapsed().as_secs_f64()
            );
            println!("{}\n", SetStats::of(&set));
        }
    }
    println!("total {:.1} s on {} threads", total.elapsed().as_secs_f64(), pool.current_num_threads());
    Ok(())
}

fn generate(robot: RobotKind, kind: GeneratorKind, count: usize, seed: u64) -> Result<PrimitiveSet> {
    let model = robot.model();
    let bar = ProgressBar::new(count as u64).with_message(format!("{robot} {kind}"));
    bar.set_style(
        ProgressStyle::with_template("{msg:28} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let set = match kind {
        GeneratorKind::Random => {
            let params = RandomParams::for_robot(robot);
            let drawn: Vec<(Origin, Primitive)> = (0..count as u32)
                .into_par_iter()
                .map(|d| {
                    let p = random_primitive(model.as_ref(), &params, seed, d);
                    bar.inc(1);
                    p.map(|p| (Origin { draw: d, piece: 0 }, p))
                })
                .collect::<Result<_, _>>()?;
            PrimitiveSet::assemble(model.as_ref(), Generator::Random(params), seed, drawn)?
        }
        GeneratorKind::TimeOptimal => {
            let params = TimeOptimalParams::for_robot(robot);
            // Consecutive batches of draws in parallel; pieces are taken in
            // draw and piece order, so the set does not depend on the batch
            // size or the number of threads.
            let batch = 8 * rayon::current_num_threads() as u32;
            let budget = draw_budget(count);
            let mut drawn = Vec::with_capacity(count);
            let mut next = 0u32;
            while drawn.len() < count {
                if next >= budget {
                    bail!("{robot}: only {} of {count} pieces after {next} draws", drawn.len());
                }
                let draws = (next..next.saturating_add(batch).min(budget))
                    .into_par_iter()
                    .map(|d| time_optimal_draw(model.as_ref(), &params, seed, d))
                    .collect::<Result<Vec<_>, _>>()?;
                let n = draws.len() as u32;
                collect_pieces(&mut drawn, next, draws, count);
                bar.set_position(drawn.len() as u64);
                next += n;
            }
            PrimitiveSet::assemble(model.as_ref(), Generator::TimeOptimal(params), seed, drawn)?
        }
    };
    bar.finish_and_clear();
    Ok(set)
}

fn print_stats(path: &Path) -> Result<()> {
    let start = Instant::now();
    let set = PrimitiveSet::load(path)?;
    let load = start.elapsed();
    let h = &set.header;
    println!(
        "{}: model {}, generator {}, seed {}, format v{}, {} ({:.2} ms to load)",
        path.display(),
        h.model_id,
        h.generator.kind(),
        h.seed,
        h.format_version,
        h.content_hash,
        load.as_secs_f64() * 1e3
    );
    println!("{}\n", SetStats::of(&set));
    Ok(())
}

/// The repository root (the folder above `xtask/`).
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}
