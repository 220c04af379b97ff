//! Records files (JSON Lines): reading with repair of an interrupted last
//! line, appending one complete, synced line per run, and merging shards.
//!
//! Crash safety: the writer appends a record and its newline with one
//! `write_all`, then flushes and syncs the file, so a crash (kill -9, power)
//! can at worst leave one partial last line. Readers treat a last line
//! without its newline that does not parse as that partial write: `Repair`
//! mode keeps a backup of the file, drops the line and says so; `Tolerant`
//! mode skips it with a note. A bad line anywhere else is corruption and an
//! error naming the file and line.

use std::collections::{HashMap, HashSet};
use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

use crate::error::BenchError;
use crate::record::{RunOutcome, RunRecord};

/// What to do with a partial last line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReadMode {
    /// Rewrite the file without it (the original is kept as a backup).
    Repair,
    /// Leave the file alone and skip the line, with a note.
    Tolerant,
}

/// The records of a file and what reading it had to do.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Loaded {
    /// The valid records, in file order.
    pub records: Vec<RunRecord>,
    /// Messages for the user (a dropped partial line, a backup made).
    pub notes: Vec<String>,
}

/// Reads a records file; a missing file reads as empty.
pub fn read_records(path: &Path, mode: ReadMode) -> Result<Loaded, BenchError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Loaded::default()),
        Err(e) => return Err(BenchError::io(path, "cannot read", e)),
    };
    let ends_with_newline = bytes.last().is_none_or(|&b| b == b'\n');
    // Split on newlines by hand so that a partial UTF-8 sequence in a cut last
    // line is seen as that line's problem, not the whole file's.
    let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    let last_index = lines.iter().rposition(|l| !l.is_empty());
    let mut out = Loaded::default();
    let mut partial_last = false;
    for (i, raw) in lines.iter().enumerate() {
        if raw.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let parsed = std::str::from_utf8(raw)
            .map_err(|e| crate::record::RecordRuleError::new("", format!("not UTF-8: {e}")))
            .and_then(RunRecord::from_json_line);
        match parsed {
            Ok(r) => out.records.push(r),
            Err(e) if Some(i) == last_index && !ends_with_newline => {
                partial_last = true;
                out.notes.push(format!(
                    "{}:{}: dropped an incomplete last line (an interrupted write): {e}",
                    path.display(),
                    i + 1
                ));
            }
            Err(e) => return Err(BenchError::Records { path: path.to_owned(), line: i + 1, reason: e.reason }),
        }
    }
    let needs_rewrite = partial_last || !ends_with_newline;
    if mode == ReadMode::Repair && needs_rewrite {
        let backup = backup_path(path);
        std::fs::copy(path, &backup).map_err(|e| BenchError::io(&backup, "cannot write backup", e))?;
        write_records_atomically(path, &out.records)?;
        out.notes.push(format!(
            "{}: repaired (original kept as {})",
            path.display(),
            backup.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
        ));
    }
    Ok(out)
}

/// Writes `records` as a whole new file: a temporary file beside `path`,
/// synced, then renamed over it (`dynoflux_records::write_atomic`).
pub fn write_records_atomically(path: &Path, records: &[RunRecord]) -> Result<(), BenchError> {
    let mut text = String::new();
    for r in records {
        text.push_str(&r.to_json_line());
        text.push('\n');
    }
    dynoflux_records::write_atomic(path, text.as_bytes()).map_err(|e| BenchError::io(path, "cannot write", e))
}

/// The exclusive right to run an experiment into a records file: an
/// advisory lock on `<records>.lock` beside it, held for the lock's
/// lifetime and released by the operating system if the process dies. A
/// separate file is locked because repairs replace the records file itself.
#[derive(Debug)]
pub struct RecordsLock {
    _file: File,
}

impl RecordsLock {
    /// Takes the lock of `records` (creating the lock file).
    pub fn acquire(records: &Path) -> Result<RecordsLock, BenchError> {
        let path = lock_path(records);
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| BenchError::io(&path, "cannot open the lock file", e))?;
        match file.try_lock() {
            Ok(()) => Ok(RecordsLock { _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(BenchError::Locked { path: records.to_owned() }),
            Err(std::fs::TryLockError::Error(e)) => Err(BenchError::io(&path, "cannot lock", e)),
        }
    }
}

/// `<records>.lock`.
pub fn lock_path(records: &Path) -> PathBuf {
    let name = records.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "records".into());
    records.with_file_name(format!("{name}.lock"))
}

/// A records file open for appending (hold its [`RecordsLock`] while
/// writing; open the writer after any repair, which replaces the file).
#[derive(Debug)]
pub struct RecordWriter {
    file: File,
    path: PathBuf,
}

impl RecordWriter {
    /// Opens (creating) `path` for appending.
    pub fn open(path: &Path) -> Result<RecordWriter, BenchError> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| BenchError::io(path, "cannot open for appending", e))?;
        Ok(RecordWriter { file, path: path.to_owned() })
    }

    /// Appends one record as one complete line, then syncs the file.
    pub fn append(&mut self, record: &RunRecord) -> Result<(), BenchError> {
        let mut line = record.to_json_line();
        line.push('\n');
        self.file.write_all(line.as_bytes()).map_err(|e| BenchError::io(&self.path, "cannot append", e))?;
        self.file.flush().map_err(|e| BenchError::io(&self.path, "cannot flush", e))?;
        self.file.sync_data().map_err(|e| BenchError::io(&self.path, "cannot sync", e))
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// What `merge` did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MergeReport {
    /// Records written.
    pub written: usize,
    /// Duplicate records left out (same experiment and run id).
    pub duplicates: usize,
    /// Notes from reading the inputs.
    pub notes: Vec<String>,
}

/// Merges records files (for example the shards of one experiment) into
/// `output`, written atomically.
///
/// Each `(experiment, run_id)` appears once: a duplicate is dropped, except
/// that a non-error record replaces an error record of the same run.
/// Records are ordered by experiment (in order of first appearance), then by
/// matrix index. Trajectory paths are rewritten to stay valid relative to
/// `output`'s folder (absolute when that is not possible). Partial last
/// lines of inputs are skipped with a note; inputs are not modified. The
/// output's lock is held while merging (an experiment running into it makes
/// the merge fail with [`BenchError::Locked`]).
pub fn merge(inputs: &[PathBuf], output: &Path) -> Result<MergeReport, BenchError> {
    let out_dir = parent_dir(output);
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, "cannot create folder", e))?;
    }
    // Never replace a records file that an experiment is appending to.
    let _lock = RecordsLock::acquire(output)?;
    let mut report = MergeReport::default();
    let mut merged: Vec<RunRecord> = Vec::new();
    let mut slot: HashMap<(String, String), usize> = HashMap::new();
    for input in inputs {
        if !input.exists() {
            return Err(BenchError::io(input, "cannot read", std::io::ErrorKind::NotFound.into()));
        }
        let loaded = read_records(input, ReadMode::Tolerant)?;
        report.notes.extend(loaded.notes);
        let in_dir = parent_dir(input);
        for mut r in loaded.records {
            if let Some(t) = &r.trajectory {
                r.trajectory = Some(rebase(&in_dir, t, &out_dir));
            }
            let key = (r.spec.experiment.clone(), r.spec.run_id.clone());
            match slot.get(&key) {
                None => {
                    slot.insert(key, merged.len());
                    merged.push(r);
                }
                Some(&i) => {
                    report.duplicates += 1;
                    if merged[i].result.outcome == RunOutcome::Error && r.result.outcome != RunOutcome::Error {
                        merged[i] = r;
                    }
                }
            }
        }
    }
    let mut experiments: Vec<String> = Vec::new();
    let mut seen = HashSet::new();
    for r in &merged {
        if seen.insert(r.spec.experiment.clone()) {
            experiments.push(r.spec.experiment.clone());
        }
    }
    merged.sort_by_key(|r| (experiments.iter().position(|e| *e == r.spec.experiment), r.spec.index));
    write_records_atomically(output, &merged)?;
    report.written = merged.len();
    Ok(report)
}

/// What [`prune_trajectories`] kept and removed.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PruneReport {
    /// Trajectory files kept: one per (scenario, configuration) cell with a
    /// solved run.
    pub kept: Vec<PathBuf>,
    /// Trajectory files deleted.
    pub removed: Vec<PathBuf>,
}

/// Keeps, in each (scenario, configuration) cell of a records file, only the
/// trajectory of its cheapest solved run (lowest `cost_best`; the earlier run
/// in file order on a tie) and deletes the other trajectory files the records
/// name. For published experiments, whose folders are committed: the records
/// stay unchanged (the other solved runs still name their files, which are
/// then absent; the report draws only the best per cell, and the witness
/// tool skips missing files with a note). Files the records do not name are
/// left alone. Missing files are not an error (a second prune does nothing).
pub fn prune_trajectories(records: &Path) -> Result<PruneReport, BenchError> {
    let _lock = RecordsLock::acquire(records)?;
    let loaded = read_records(records, ReadMode::Tolerant)?;
    let dir = parent_dir(records);
    let mut best: HashMap<(String, String), usize> = HashMap::new();
    for (i, r) in loaded.records.iter().enumerate() {
        let (Some(cost), Some(_), true) = (r.result.cost_best, &r.trajectory, r.solved()) else { continue };
        let key = (r.spec.scenario.clone(), r.spec.config.clone());
        match best.get(&key) {
            Some(&j) if loaded.records[j].result.cost_best.is_some_and(|c| c <= cost) => {}
            _ => {
                best.insert(key, i);
            }
        }
    }
    let keep: HashSet<usize> = best.values().copied().collect();
    let mut report = PruneReport::default();
    for (i, r) in loaded.records.iter().enumerate() {
        let Some(t) = &r.trajectory else { continue };
        let file = dir.join(t);
        if keep.contains(&i) {
            report.kept.push(file);
        } else if file.exists() {
            std::fs::remove_file(&file).map_err(|e| BenchError::io(&file, "cannot delete", e))?;
            report.removed.push(file);
        }
    }
    report.kept.sort();
    Ok(report)
}

/// The folder a records file's relative trajectory paths start from.
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// `rel` (relative to `from`) re-expressed relative to `to`: kept as is when
/// the folders are the same, the path below `to` when it lies there, else
/// absolute.
fn rebase(from: &Path, rel: &str, to: &Path) -> String {
    if Path::new(rel).is_absolute() {
        return rel.to_owned();
    }
    let abs_from = absolute(from);
    let abs_to = absolute(to);
    if abs_from == abs_to {
        return rel.to_owned();
    }
    let target = normalize(&abs_from.join(rel));
    match target.strip_prefix(&abs_to) {
        Ok(below) => below.to_string_lossy().into_owned(),
        Err(_) => target.to_string_lossy().into_owned(),
    }
}

fn absolute(p: &Path) -> PathBuf {
    normalize(&std::path::absolute(p).unwrap_or_else(|_| p.to_owned()))
}

/// Removes `.` and resolves `..` lexically.
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// A backup name that does not exist yet: `name.bak`, `name.bak2`, ...
fn backup_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "records".into());
    (1..)
        .map(|i| path.with_file_name(if i == 1 { format!("{name}.bak") } else { format!("{name}.bak{i}") }))
        .find(|p| !p.exists())
        .unwrap_or_else(|| path.with_file_name(format!("{name}.bak")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::tests::solved_record;
    use crate::record::{RunOutcome, RunResult, run_id};

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dynoflux-store-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn record(seed: u64) -> RunRecord {
        let mut r = solved_record();
        r.spec.seed = seed;
        r.spec.index = seed;
        r.spec.run_id = run_id(&r.spec.scenario, &r.spec.config, seed);
        r
    }

    #[test]
    fn pruning_keeps_the_cheapest_trajectory_of_each_cell() {
        let dir = temp_dir("prune");
        let path = dir.join("records.jsonl");
        std::fs::create_dir_all(dir.join("trajectories")).unwrap();
        let mut records = Vec::new();
        for (seed, cost, config) in [(0, 11.0, "p"), (1, 9.0, "p"), (2, 9.0, "p"), (3, 20.0, "q")] {
            let mut r = record(seed);
            r.spec.config = config.into();
            r.spec.run_id = run_id(&r.spec.scenario, config, seed);
            r.result.cost_best = Some(cost);
            r.result.cost_first = Some(cost);
            r.result.trace = vec![(1.5, cost)];
            let name = r.spec.trajectory_file();
            std::fs::write(dir.join(&name), "{}").unwrap();
            r.trajectory = Some(name);
            records.push(r);
        }
        let stray = dir.join("trajectories/not-named.json");
        std::fs::write(&stray, "{}").unwrap();
        write_records_atomically(&path, &records).unwrap();
        let report = prune_trajectories(&path).unwrap();
        let named = |i: usize| dir.join(records[i].trajectory.as_ref().unwrap());
        let mut kept = vec![named(1), named(3)];
        kept.sort();
        assert_eq!(report.kept, kept, "the cheapest of p (the first of a tie) and the only one of q");
        assert_eq!(report.removed, vec![named(0), named(2)]);
        assert!(named(1).exists() && named(3).exists() && !named(0).exists() && !named(2).exists());
        assert!(stray.exists(), "files the records do not name stay");
        assert_eq!(read_records(&path, ReadMode::Tolerant).unwrap().records, records, "the records are unchanged");
        assert!(prune_trajectories(&path).unwrap().removed.is_empty(), "a second prune removes nothing");
    }

    #[test]
    fn appended_records_read_back() {
        let dir = temp_dir("append");
        let path = dir.join("records.jsonl");
        let lock = RecordsLock::acquire(&path).unwrap();
        let mut w = RecordWriter::open(&path).unwrap();
        w.append(&record(0)).unwrap();
        w.append(&record(1)).unwrap();
        assert!(matches!(RecordsLock::acquire(&path), Err(BenchError::Locked { .. })));
        drop((w, lock));
        drop(RecordsLock::acquire(&path).unwrap());
        let loaded = read_records(&path, ReadMode::Repair).unwrap();
        assert_eq!(loaded.records, vec![record(0), record(1)]);
        assert!(loaded.notes.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_partial_last_line_is_repaired_with_a_backup() {
        let dir = temp_dir("repair");
        let path = dir.join("records.jsonl");
        let full = format!("{}\n{}\n", record(0).to_json_line(), record(1).to_json_line());
        let cut = &full[..full.len() - 20];
        std::fs::write(&path, cut).unwrap();

        let tolerant = read_records(&path, ReadMode::Tolerant).unwrap();
        assert_eq!(tolerant.records, vec![record(0)]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), cut, "tolerant reading leaves the file alone");

        let repaired = read_records(&path, ReadMode::Repair).unwrap();
        assert_eq!(repaired.records, vec![record(0)]);
        assert!(repaired.notes.iter().any(|n| n.contains("incomplete last line")), "{:?}", repaired.notes);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{}\n", record(0).to_json_line()));
        assert_eq!(std::fs::read_to_string(dir.join("records.jsonl.bak")).unwrap(), cut);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_complete_last_line_without_newline_gets_one() {
        let dir = temp_dir("newline");
        let path = dir.join("records.jsonl");
        std::fs::write(&path, record(0).to_json_line()).unwrap();
        let loaded = read_records(&path, ReadMode::Repair).unwrap();
        assert_eq!(loaded.records.len(), 1);
        assert!(std::fs::read_to_string(&path).unwrap().ends_with('\n'));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bad_middle_line_is_an_error_with_its_line() {
        let dir = temp_dir("corrupt");
        let path = dir.join("records.jsonl");
        std::fs::write(&path, format!("{}\n{{\"schema\": 3\n{}\n", record(0).to_json_line(), record(1).to_json_line()))
            .unwrap();
        let e = read_records(&path, ReadMode::Repair).unwrap_err();
        assert!(matches!(e, BenchError::Records { line: 2, .. }), "{e}");
        assert!(e.to_string().contains("records.jsonl:2:"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn merge_dedupes_prefers_non_errors_and_rebases_paths() {
        let dir = temp_dir("merge");
        std::fs::create_dir_all(dir.join("a")).unwrap();
        let (a, b) = (dir.join("a/shard1.jsonl"), dir.join("shard2.jsonl"));
        let mut failed = record(1);
        failed.result = RunResult::error("killed", 1.0, None);
        failed.trajectory = None;
        write_records_atomically(&a, &[record(2), failed, record(0)]).unwrap();
        write_records_atomically(&b, &[record(1), record(0)]).unwrap();
        let out = dir.join("merged.jsonl");
        let report = merge(&[a, b], &out).unwrap();
        assert_eq!((report.written, report.duplicates), (3, 2));
        let merged = read_records(&out, ReadMode::Tolerant).unwrap().records;
        assert_eq!(merged.iter().map(|r| r.spec.seed).collect::<Vec<_>>(), vec![0, 1, 2]);
        assert!(merged.iter().all(|r| r.result.outcome == RunOutcome::Solved));
        assert_eq!(merged[0].trajectory.as_deref(), Some("a/trajectories/x.json"));
        assert_eq!(merged[1].trajectory.as_deref(), Some("trajectories/x.json"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
