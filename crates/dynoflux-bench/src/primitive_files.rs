//! Choosing the primitive file and count of a run.
//!
//! Per robot a configuration names a generator kind (default `random`), a
//! count (default: the shipped default, 1000, or 3000 for the planar rotor)
//! or an explicit file. Without a file, the harness uses
//! `primitives/<robot>/<kind>_<count>.dfp` if it exists, else the first
//! `count` primitives of the largest `primitives/<robot>/<kind>_<N>.dfp`
//! with `N >= count` (files are in spread order, so any prefix is a
//! well-spread subset). Asking for more primitives than a file holds is an
//! error, never a silent cap.

use std::path::Path;

use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::set::{EXTENSION, default_count, set_path};
use dynoflux_primitives::{GeneratorKind, PrimitiveSet};

use crate::error::BenchError;

/// What a configuration asks for one robot.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct PrimitiveRequest {
    /// Generator kind (`None`: random).
    pub kind: Option<GeneratorKind>,
    /// Count (`None`: the robot's default, or the whole explicit file).
    pub count: Option<usize>,
    /// Explicit file relative to the repository root.
    pub path: Option<String>,
}

/// The primitives a run uses.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrimitiveUse {
    /// File relative to the repository root (`/`-separated).
    pub path: String,
    /// The number of primitives used (the file's first ones).
    pub count: usize,
    /// Content hash of the used primitives (after truncation).
    pub hash: String,
}

/// Resolves `request` for `robot` under `root` and loads the file to count
/// and hash the used primitives (and to check that it is for this robot).
/// `origin` (the experiment file) names the source of the request in errors.
pub fn resolve_primitives(
    root: &Path,
    robot: RobotKind,
    request: &PrimitiveRequest,
    origin: &str,
) -> Result<PrimitiveUse, BenchError> {
    let key = format!("primitives.{}", robot.name());
    let model = robot.model();
    let (path, count) = match &request.path {
        Some(p) => (p.clone(), request.count),
        None => {
            let kind = request.kind.unwrap_or(GeneratorKind::Random);
            let count = request.count.unwrap_or_else(|| default_count(robot));
            (choose_file(root, robot, kind, count).map_err(|r| BenchError::config(origin, &key, r))?, Some(count))
        }
    };
    let mut set = PrimitiveSet::load_for(&root.join(&path), &*model)?;
    let count = count.unwrap_or(set.len());
    if count > set.len() {
        return Err(BenchError::config(
            origin,
            key,
            format!("{path} holds {} primitives, the experiment asks for {count}", set.len()),
        ));
    }
    set.truncate(count);
    Ok(PrimitiveUse { path, count, hash: set.header.content_hash.clone() })
}

/// The exact-size file if present, else the largest file of that kind with
/// at least `count` primitives (by the count in its name).
fn choose_file(root: &Path, robot: RobotKind, kind: GeneratorKind, count: usize) -> Result<String, String> {
    let rel = |p: &Path| p.strip_prefix(root).unwrap_or(p).to_string_lossy().replace('\\', "/");
    let prims = root.join("primitives");
    let exact = set_path(&prims, robot, kind, count);
    if exact.is_file() {
        return Ok(rel(&exact));
    }
    let dir = prims.join(robot.name());
    let prefix = format!("{}_", kind.file_stem());
    let suffix = format!(".{EXTENSION}");
    let mut sizes: Vec<usize> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(Result::ok)
                .filter_map(|e| e.file_name().into_string().ok())
                .filter_map(|n| n.strip_prefix(&prefix)?.strip_suffix(&suffix)?.parse().ok())
                .collect()
        })
        .unwrap_or_default();
    sizes.sort_unstable();
    match sizes.last() {
        Some(&n) if n >= count => Ok(rel(&set_path(&prims, robot, kind, n))),
        Some(&n) => Err(format!(
            "the largest {} set of {robot} in {} has {n} primitives, the experiment asks for {count}",
            kind.name(),
            rel(&dir)
        )),
        None => Err(format!(
            "no {} primitive file for {robot} (expected {}; generate it with `cargo xtask gen-primitives`)",
            kind.name(),
            rel(&exact)
        )),
    }
}
