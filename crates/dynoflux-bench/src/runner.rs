//! The parent of an experiment: keeps `jobs` worker processes busy, records
//! each run as it ends, and survives whatever a run does.
//!
//! - Each run is a child process (`<exe> worker --watch-stdin`) that gets its
//!   [`WorkerRequest`] as one JSON line on stdin and answers with one
//!   [`RunResult`] line on stdout. The parent keeps the child's stdin open;
//!   when the parent dies, the child sees end-of-file and exits, so no
//!   orphan keeps a core busy.
//! - A child that exits non-zero (a panic, an abort) or prints no valid
//!   result becomes an `error` record with the tail of its stderr. A child
//!   still running at `grace.kill_after(time_limit)` is killed and recorded
//!   as an error.
//! - Records are appended by the parent's main thread only, one complete
//!   line each, synced (see `store`), so an interruption loses at most the
//!   runs in flight.
//! - On start, the existing records file is read (a partial last line is
//!   repaired, with a backup) and runs that already have a record are
//!   skipped; `retry_errors` first removes the error records so that those
//!   runs are made again. Records made under other settings (limits, the
//!   `stop_at_first_solution` mode, parameters, inputs) are refused, not
//!   mixed.

use std::collections::HashSet;
use std::io::{BufRead as _, IsTerminal as _, Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use crate::error::BenchError;
use crate::matrix::{Experiment, RunPlan, Shard};
use crate::provenance::{git_rev, machine, unix_now};
use crate::record::{Machine, Provenance, RunOutcome, RunRecord, RunResult};
use crate::store::{ReadMode, RecordWriter, RecordsLock, read_records, write_records_atomically};
use crate::worker::WorkerRequest;

/// When a run that does not end is killed: at `factor * time_limit + extra`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grace {
    /// Multiplier of the time limit (default 1.5).
    pub factor: f64,
    /// Extra seconds (default 10 s: loading, indexing, a last DDP call).
    pub extra: f64,
}

impl Default for Grace {
    fn default() -> Self {
        Grace { factor: 1.5, extra: 10.0 }
    }
}

impl Grace {
    /// The kill deadline [s after the worker's start] for `time_limit` [s].
    pub fn kill_after(&self, time_limit: f64) -> f64 {
        self.factor * time_limit + self.extra
    }
}

/// How to run an experiment.
#[derive(Clone, Debug)]
pub struct RunnerOptions {
    /// The `dynoflux-bench` executable whose `worker` subcommand makes a run.
    pub worker_exe: PathBuf,
    /// Repository root (scenario and primitive paths start here).
    pub root: PathBuf,
    /// Output folder (trajectories go below it).
    pub out_dir: PathBuf,
    /// The records file.
    pub records: PathBuf,
    /// Parallel runs (0: all cores; the experiment's value unless set).
    pub jobs: Option<usize>,
    /// Run only this shard of the matrix.
    pub shard: Option<Shard>,
    /// Kill deadline.
    pub grace: Grace,
    /// Make the runs with error records again.
    pub retry_errors: bool,
    /// Offer the test planners to the workers.
    pub test_planners: bool,
    /// Draw a progress bar (on a terminal) or print one line per run (`Some(false)`:
    /// lines; `None`: decide by whether stderr is a terminal; also see `quiet`).
    pub progress_bar: Option<bool>,
    /// Print nothing while running.
    pub quiet: bool,
}

/// What one invocation did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunnerReport {
    /// Runs of the matrix (this shard).
    pub planned: usize,
    /// Runs skipped because they already had a record.
    pub skipped: usize,
    /// Runs made now.
    pub ran: usize,
    /// Of those, solved.
    pub solved: usize,
    /// Of those, errors.
    pub errors: usize,
    /// Notes (repairs, removed error records).
    pub notes: Vec<String>,
}

/// Runs the runs of `experiment` (this shard) that have no record yet.
pub fn run_experiment(experiment: &Experiment, opts: &RunnerOptions) -> Result<RunnerReport, BenchError> {
    let root = std::path::absolute(&opts.root).map_err(|e| BenchError::io(&opts.root, "cannot resolve", e))?;
    let out_dir = std::path::absolute(&opts.out_dir).map_err(|e| BenchError::io(&opts.out_dir, "cannot resolve", e))?;
    std::fs::create_dir_all(out_dir.join("trajectories"))
        .map_err(|e| BenchError::io(&out_dir, "cannot create folder", e))?;
    if let Some(dir) = opts.records.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, "cannot create folder", e))?;
    }
    // Take the lock before reading, so that a concurrent experiment cannot
    // append between our read and our first write.
    let _lock = RecordsLock::acquire(&opts.records)?;
    let mut report = RunnerReport::default();
    let mut loaded = read_records(&opts.records, ReadMode::Repair)?;
    report.notes.append(&mut loaded.notes);
    let mut existing = loaded.records;
    if opts.retry_errors && existing.iter().any(|r| r.result.outcome == RunOutcome::Error) {
        let before = existing.len();
        existing.retain(|r| r.result.outcome != RunOutcome::Error);
        write_records_atomically(&opts.records, &existing)?;
        report.notes.push(format!("removed {} error records to run them again", before - existing.len()));
    }
    check_compatible(&existing, experiment, &opts.records)?;
    // Opened after any repair or rewrite (both replace the file).
    let mut writer = RecordWriter::open(&opts.records)?;

    let plans: Vec<RunPlan> =
        experiment.plans().into_iter().filter(|p| opts.shard.is_none_or(|s| s.contains(p.index))).collect();
    report.planned = plans.len();
    let done: HashSet<&str> = existing.iter().map(|r| r.spec.run_id.as_str()).collect();
    let todo: Vec<RunPlan> = plans.iter().filter(|p| !done.contains(p.run_id.as_str())).cloned().collect();
    report.skipped = plans.len() - todo.len();

    let jobs = match opts.jobs.unwrap_or(experiment.jobs) {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        j => j,
    }
    .min(todo.len().max(1));
    let (rev, mach) = (git_rev(&root), machine());
    let progress = Progress::new(opts, todo.len() as u64);
    progress.start(&report, jobs, experiment.time_limit, todo.len());

    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<RunRecord>();
    let mut write_error: Option<BenchError> = None;
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (todo, next, root, out_dir, rev, mach) = (&todo, &next, &root, &out_dir, &rev, &mach);
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(plan) = todo.get(i) else { break };
                    let request = WorkerRequest {
                        plan: plan.clone(),
                        root: root.clone(),
                        out_dir: out_dir.clone(),
                        test_planners: opts.test_planners,
                    };
                    let started_unix = unix_now();
                    let result = run_child(&opts.worker_exe, &request, opts.grace.kill_after(plan.time_limit));
                    let record = assemble(plan, result, rev, mach, started_unix);
                    if tx.send(record).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for record in rx {
            if write_error.is_some() {
                continue;
            }
            report.ran += 1;
            report.solved += usize::from(record.solved());
            report.errors += usize::from(record.result.outcome == RunOutcome::Error);
            if let Err(e) = writer.append(&record) {
                // Stop handing out runs; the ones in flight finish unrecorded.
                next.store(usize::MAX / 2, Ordering::SeqCst);
                write_error = Some(e);
                continue;
            }
            progress.finished(&record, &report);
        }
    });
    progress.done();
    match write_error {
        Some(e) => Err(e),
        None => Ok(report),
    }
}

/// Refuses to resume into a records file whose runs were made under other
/// settings: another experiment, time limit, iteration limit or
/// `stop_at_first_solution` mode, or, for a configuration label and scenario
/// of this experiment, other parameter values, other primitives or another
/// version of the scenario file.
fn check_compatible(existing: &[RunRecord], exp: &Experiment, path: &Path) -> Result<(), BenchError> {
    let fresh = "use another --experiment (or --out) to keep the runs comparable";
    for record in existing {
        let r = &record.spec;
        let config = exp.configs.iter().find(|c| c.label == r.config);
        let scenario = exp.scenarios.iter().find(|s| s.name == r.scenario);
        let primitives = config.zip(scenario).and_then(|(c, s)| c.primitives.get(&s.robot));
        let reason = if r.experiment != exp.name {
            format!(
                "holds runs of experiment `{}`, not `{}`: use another --out or --experiment",
                r.experiment, exp.name
            )
        } else if r.time_limit != exp.time_limit || r.iteration_limit != exp.iteration_limit {
            format!(
                "holds runs with time limit {} s and iteration limit {:?}, this invocation asks for {} s and {:?}: \
                 {fresh}",
                r.time_limit, r.iteration_limit, exp.time_limit, exp.iteration_limit
            )
        } else if r.stop_at_first_solution != exp.stop_at_first_solution {
            format!(
                "holds runs with stop_at_first_solution = {}, this invocation asks for {} (first-solution and \
                 anytime costs must not mix): {fresh}",
                r.stop_at_first_solution, exp.stop_at_first_solution
            )
        } else if config.is_some_and(|c| c.params != r.params) {
            format!("holds runs of `{}` with other parameter values than now: {fresh}", r.config)
        } else if primitives.is_some_and(|p| p.hash != r.primitives_hash) {
            format!("holds runs of `{}` on {} with other primitives than now: {fresh}", r.config, r.scenario)
        } else if scenario.is_some_and(|s| s.hash != r.scenario_hash) {
            format!("holds runs on {} made before its scenario file changed: {fresh}", r.scenario_file)
        } else {
            continue;
        };
        return Err(BenchError::Mismatch { path: path.to_owned(), reason });
    }
    Ok(())
}

/// The record of `plan` with the worker's `result` ([`RunRecord::assemble`]:
/// a result that breaks the record rules, a worker bug, becomes an error
/// record saying so).
pub fn assemble(plan: &RunPlan, result: RunResult, git_rev: &str, machine: &Machine, started_unix: u64) -> RunRecord {
    let provenance = Provenance { git_rev: git_rev.to_owned(), machine: machine.clone(), started_unix };
    RunRecord::assemble(plan.clone(), result, provenance)
}

/// Bytes of a child's stderr kept for the error message.
const STDERR_TAIL: usize = 4000;

/// Runs one request in a child process; never fails (problems become error results).
pub fn run_child(exe: &Path, request: &WorkerRequest, kill_after: f64) -> RunResult {
    let started = Instant::now();
    let elapsed = || started.elapsed().as_secs_f64();
    let mut child = match Command::new(exe)
        .args(["worker", "--watch-stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return RunResult::error(format!("cannot start the worker {}: {e}", exe.display()), 0.0, None),
    };
    let mut stdin = child.stdin.take();
    let line = serde_json::to_string(request).unwrap_or_default() + "\n";
    if let Some(s) = stdin.as_mut() {
        // A failed write shows up as the child's failure below.
        let _ = s.write_all(line.as_bytes()).and_then(|()| s.flush());
    }
    let stdout = child.stdout.take().map(|mut out| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = out.read_to_string(&mut text);
            text
        })
    });
    let stderr = child.stderr.take().map(|err| {
        std::thread::spawn(move || {
            let mut tail: Vec<u8> = Vec::new();
            let mut reader = std::io::BufReader::new(err);
            let mut buf = Vec::new();
            while reader.read_until(b'\n', &mut buf).is_ok_and(|n| n > 0) {
                tail.extend_from_slice(&buf);
                buf.clear();
                if tail.len() > 2 * STDERR_TAIL {
                    tail.drain(..tail.len() - STDERR_TAIL);
                }
            }
            String::from_utf8_lossy(&tail[tail.len().saturating_sub(STDERR_TAIL)..]).into_owned()
        })
    });
    let status = wait_or_kill(&mut child, kill_after);
    drop(stdin);
    let out = stdout.and_then(|h| h.join().ok()).unwrap_or_default();
    let err = stderr.and_then(|h| h.join().ok()).unwrap_or_default();
    let err = err.trim();
    match status {
        Waited::Killed => RunResult::error(
            format!("killed after {:.1} s: the run did not end within its time limit plus grace", elapsed()),
            elapsed(),
            None,
        ),
        Waited::Failed(e) => RunResult::error(format!("cannot wait for the worker: {e}"), elapsed(), None),
        Waited::Exited(s) if !s.success() => {
            RunResult::error(format!("worker exited with {s}: {}", failure_message(err)), elapsed(), None)
        }
        Waited::Exited(_) => {
            let last = out.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
            serde_json::from_str::<RunResult>(last).unwrap_or_else(|e| {
                RunResult::error(format!("worker printed no valid result ({e}); stderr: {err}"), elapsed(), None)
            })
        }
    }
}

/// The informative part of a failed worker's stderr: a panic's message
/// without the stack backtrace that follows it (`RUST_BACKTRACE`), else the
/// last lines.
fn failure_message(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().collect();
    if let Some(start) = lines.iter().rposition(|l| l.contains("panicked at")) {
        let end =
            lines[start..].iter().position(|l| l.starts_with("stack backtrace:") || l.starts_with("note: run with"));
        let end = end.map_or(lines.len(), |e| start + e);
        return lines[start..end].join("\n");
    }
    match lines.len() {
        0 => "(stderr empty)".into(),
        n => lines[n.saturating_sub(20)..].join("\n"),
    }
}

enum Waited {
    Exited(std::process::ExitStatus),
    Killed,
    Failed(std::io::Error),
}

fn wait_or_kill(child: &mut Child, kill_after: f64) -> Waited {
    let started = Instant::now();
    let deadline = Duration::from_secs_f64(kill_after.max(0.0));
    loop {
        match child.try_wait() {
            Ok(Some(s)) => return Waited::Exited(s),
            Ok(None) => {}
            Err(e) => return Waited::Failed(e),
        }
        if started.elapsed() >= deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Waited::Killed;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The progress display: an indicatif bar on a terminal, else one line per run.
struct Progress {
    bar: Option<ProgressBar>,
    quiet: bool,
    total: u64,
}

impl Progress {
    fn new(opts: &RunnerOptions, total: u64) -> Progress {
        let draw = !opts.quiet && opts.progress_bar.unwrap_or_else(|| std::io::stderr().is_terminal());
        let bar = draw.then(|| {
            let bar = ProgressBar::new(total);
            let style = ProgressStyle::with_template(
                "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {msg}, ETA {eta_precise}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_message("0 solved");
            bar
        });
        Progress { bar, quiet: opts.quiet, total }
    }

    fn line(&self, s: &str) {
        match &self.bar {
            Some(b) => b.println(s),
            None if !self.quiet => eprintln!("{s}"),
            None => {}
        }
    }

    fn start(&self, report: &RunnerReport, jobs: usize, time_limit: f64, todo: usize) {
        for n in &report.notes {
            self.line(&format!("note: {n}"));
        }
        let worst = (todo as f64 / jobs as f64).ceil() * time_limit;
        self.line(&format!(
            "{} runs planned, {} already recorded, {todo} to run on {jobs} workers (time limit {time_limit} s; \
             at most about {:.1} min)",
            report.planned,
            report.skipped,
            worst / 60.0
        ));
    }

    fn finished(&self, record: &RunRecord, report: &RunnerReport) {
        let (spec, r) = (&record.spec, &record.result);
        let what = match r.outcome {
            RunOutcome::Solved => format!(
                "solved, t_1 {:.2} s, c {:.2} s",
                r.t_first.unwrap_or_default(),
                r.cost_best.unwrap_or_default()
            ),
            RunOutcome::Error => format!("ERROR: {}", r.error.as_deref().unwrap_or_default()),
            o => o.name().to_owned(),
        };
        match &self.bar {
            Some(b) => {
                b.inc(1);
                let errors = if report.errors > 0 { format!(", {} errors", report.errors) } else { String::new() };
                b.set_message(format!("{} solved{errors}", report.solved));
                if r.outcome == RunOutcome::Error {
                    b.println(format!("{}: {what}", spec.run_id));
                }
            }
            None => self.line(&format!("[{}/{}] {}: {what}", report.ran, self.total, spec.run_id)),
        }
    }

    fn done(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
