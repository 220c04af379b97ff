//! Experiment files: profiles (`profiles/quick.toml`, `profiles/paper.toml`,
//! or a user's file) and sweeps (the same format with a `[grid]`), and the
//! command-line overrides applied to them.
//!
//! This module only parses and checks the document's shape and values;
//! `matrix::resolve` turns it into runs (finding scenario files, making
//! planners, choosing primitive files). docs/benchmark.md documents the
//! keys; unknown keys are errors, so that a typo cannot silently change an
//! experiment.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::BenchError;
use crate::record::TagValue;

/// The shipped quick profile (the README's command).
pub const QUICK: &str = include_str!("../profiles/quick.toml");
/// The shipped paper profile (the full protocol).
pub const PAPER: &str = include_str!("../profiles/paper.toml");

/// Grid keys handled by the harness rather than by `Planner::set_param`.
pub const GRID_PRIMITIVE_COUNT: &str = "primitive_count";
/// Grid key choosing the primitive generator kind (`random` / `time-optimal`).
pub const GRID_PRIMITIVE_KIND: &str = "primitive_kind";

/// One experiment file (TOML). Times in seconds.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Default experiment name (the results folder); `--experiment` overrides it.
    pub name: String,
    /// What the experiment is for.
    #[serde(default)]
    pub description: String,
    /// Scenario files relative to the repository root, as globs (`*`, `?`,
    /// `**`) or names (`unicycle1/wait` means `scenarios/unicycle1/wait.toml`).
    pub scenarios: Vec<String>,
    /// Planner names with default parameters; `"all"` means every planner
    /// of the planners crate's registry.
    #[serde(default)]
    pub planners: Vec<String>,
    /// Planner configurations with parameter overrides.
    #[serde(default)]
    pub configs: Vec<ConfigEntry>,
    /// Number of runs per (scenario, configuration): seed indices `0..runs`.
    pub runs: Option<u64>,
    /// Explicit seed indices (instead of `runs`).
    pub seeds: Option<Vec<u64>>,
    /// Wall-clock limit of each run's `solve` [s].
    pub time_limit: f64,
    /// Optional iteration limit of each run (whichever limit comes first).
    pub iteration_limit: Option<u64>,
    /// End each run at its first solution (besides the limits), for studies
    /// of sr and t_1 only: the recorded costs are then first-solution costs.
    #[serde(default)]
    pub stop_at_first_solution: bool,
    /// Runs in parallel (worker processes); 0 or absent: all cores.
    pub jobs: Option<usize>,
    /// Which primitive file each robot uses.
    #[serde(default)]
    pub primitives: PrimitivesEntry,
    /// Parameter values applied to every configuration (by name).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// A sweep's grid: parameter name -> values; the configurations are the
    /// Cartesian product of the planners with every grid point.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<GridValue>>,
}

/// One `[[configs]]` entry.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigEntry {
    /// Planner name.
    pub planner: String,
    /// Label in records and tables (default: the planner name with the
    /// overrides, `st-db-rrt[delta=0.2]`).
    pub label: Option<String>,
    /// Parameter overrides by name.
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
}

/// `[primitives]`: defaults for every robot, and per-robot tables.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrimitivesEntry {
    /// Generator kind for every robot: `random` (default) or `time-optimal`.
    pub kind: Option<String>,
    /// Number of primitives for every robot (default: the shipped default,
    /// 1000, or 3000 for the planar rotor).
    pub count: Option<usize>,
    /// Per-robot choice for unicycle1.
    pub unicycle1: Option<RobotPrimitives>,
    /// Per-robot choice for unicycle2.
    pub unicycle2: Option<RobotPrimitives>,
    /// Per-robot choice for car_with_trailer.
    pub car_with_trailer: Option<RobotPrimitives>,
    /// Per-robot choice for planar_rotor.
    pub planar_rotor: Option<RobotPrimitives>,
}

/// `[primitives.<robot>]`: overrides for one robot.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotPrimitives {
    /// Generator kind.
    pub kind: Option<String>,
    /// Number of primitives (the file's first ones).
    pub count: Option<usize>,
    /// An explicit primitive file, relative to the repository root.
    pub path: Option<String>,
}

/// A grid value: a number or a text.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum GridValue {
    /// A number (integers are read as numbers too).
    Number(f64),
    /// A text (a primitive kind).
    Text(String),
}

impl From<&GridValue> for TagValue {
    fn from(v: &GridValue) -> Self {
        match v {
            GridValue::Number(x) => TagValue::Number(*x),
            GridValue::Text(s) => TagValue::Text(s.clone()),
        }
    }
}

/// Values given on the command line; each replaces the file's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Experiment name.
    pub experiment: Option<String>,
    /// Scenario globs or names.
    pub scenarios: Option<Vec<String>>,
    /// Planner names or configuration labels: keeps the file's
    /// configurations of these planners (or with these labels) and adds a
    /// default configuration for every other name.
    pub planners: Option<Vec<String>>,
    /// Runs (seed indices `0..runs`).
    pub runs: Option<u64>,
    /// Time limit [s].
    pub time_limit: Option<f64>,
    /// Iteration limit.
    pub iteration_limit: Option<u64>,
    /// Whether each run ends at its first solution.
    pub stop_at_first_solution: Option<bool>,
    /// Parallel runs.
    pub jobs: Option<usize>,
}

impl ExperimentFile {
    /// Parses and checks an experiment file's text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<ExperimentFile, BenchError> {
        let file: ExperimentFile = toml::from_str(text).map_err(|e| {
            if let Some(error) = non_boolean_key(text, origin) {
                return error;
            }
            let place = e.span().map(|s| line_column(text, s.start));
            let reason = match place {
                Some((l, c)) => format!("line {l}, column {c}: {}", e.message()),
                None => e.message().to_owned(),
            };
            BenchError::config(origin, "", reason)
        })?;
        file.check(origin)?;
        Ok(file)
    }

    /// Reads `quick`, `paper` (the shipped profiles) or a file path.
    pub fn load(profile: &str) -> Result<(ExperimentFile, String), BenchError> {
        match profile {
            "quick" => Ok((Self::from_toml_str(QUICK, "profiles/quick.toml")?, "profiles/quick.toml".into())),
            "paper" => Ok((Self::from_toml_str(PAPER, "profiles/paper.toml")?, "profiles/paper.toml".into())),
            path => {
                let text =
                    std::fs::read_to_string(path).map_err(|e| BenchError::io(Path::new(path), "cannot read", e))?;
                Ok((Self::from_toml_str(&text, path)?, path.to_owned()))
            }
        }
    }

    /// Whether this is a sweep (has a non-empty grid).
    pub fn is_sweep(&self) -> bool {
        !self.grid.is_empty()
    }

    /// Applies command-line overrides, then checks the result again.
    pub fn apply(&mut self, o: &Overrides, origin: &str) -> Result<(), BenchError> {
        if let Some(e) = &o.experiment {
            self.name = e.clone();
        }
        if let Some(s) = &o.scenarios {
            self.scenarios = s.clone();
        }
        if let Some(names) = &o.planners {
            let configs: Vec<ConfigEntry> = self
                .configs
                .iter()
                .filter(|c| names.contains(&c.planner) || c.label.as_ref().is_some_and(|l| names.contains(l)))
                .cloned()
                .collect();
            let covered =
                |n: &String| configs.iter().any(|c| c.planner == *n || c.label.as_ref().is_some_and(|l| l == n));
            self.planners = names.iter().filter(|n| !covered(n)).cloned().collect();
            self.configs = configs;
        }
        if let Some(r) = o.runs {
            // A profile that lists its seeds (the published ones list exam
            // seeds, 1000 and up) keeps the first `r` of them, so that a
            // shorter run of it never falls back onto the tuning seeds.
            match self.seeds.take() {
                Some(s) if r as usize <= s.len() => self.seeds = Some(s[..r as usize].to_vec()),
                Some(s) => {
                    let next = s.iter().max().map_or(0, |m| m + 1);
                    let more = r as usize - s.len();
                    self.seeds = Some(s.into_iter().chain((next..).take(more)).collect());
                }
                None => self.runs = Some(r),
            }
        }
        if let Some(t) = o.time_limit {
            self.time_limit = t;
        }
        if let Some(i) = o.iteration_limit {
            self.iteration_limit = Some(i);
        }
        if let Some(b) = o.stop_at_first_solution {
            self.stop_at_first_solution = b;
        }
        if let Some(j) = o.jobs {
            self.jobs = Some(j);
        }
        self.check(origin)
    }

    /// The seed indices of the runs, in order.
    pub fn seed_list(&self) -> Vec<u64> {
        match (&self.seeds, self.runs) {
            (Some(s), _) => {
                let mut out = Vec::new();
                for &x in s {
                    if !out.contains(&x) {
                        out.push(x);
                    }
                }
                out
            }
            (None, Some(r)) => (0..r).collect(),
            (None, None) => Vec::new(),
        }
    }

    /// Checks the values that do not need the repository (see `resolve` for the rest).
    fn check(&self, origin: &str) -> Result<(), BenchError> {
        let bad = |key: &str, reason: &str| Err(BenchError::config(origin, key, reason));
        if self.name.trim().is_empty() || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) {
            return bad("name", "must be a non-empty folder name of letters, digits, `-`, `_` and `.`");
        }
        if self.scenarios.is_empty() {
            return bad("scenarios", "must name at least one scenario");
        }
        if self.planners.is_empty() && self.configs.is_empty() {
            return bad("planners", "must name at least one planner (or give [[configs]])");
        }
        match (&self.runs, &self.seeds) {
            (Some(_), Some(_)) => return bad("seeds", "give either `runs` or `seeds`, not both"),
            (None, None) => return bad("runs", "missing: give `runs` (seeds 0..runs) or `seeds`"),
            (Some(0), _) => return bad("runs", "must be at least 1"),
            (_, Some(s)) if s.is_empty() => return bad("seeds", "must not be empty"),
            _ => {}
        }
        if !(self.time_limit.is_finite() && self.time_limit > 0.0) {
            return bad("time_limit", &format!("must be a positive number of seconds, got {}", self.time_limit));
        }
        if self.iteration_limit == Some(0) {
            return bad("iteration_limit", "must be at least 1");
        }
        for (i, c) in self.configs.iter().enumerate() {
            if c.label.as_ref().is_some_and(|l| l.is_empty() || l.contains('|')) {
                return bad(&format!("configs[{i}].label"), "must be non-empty and must not contain `|`");
            }
        }
        let kinds = std::iter::once(("primitives.kind".to_owned(), &self.primitives.kind)).chain(
            self.primitives.robots().into_iter().map(|(robot, r)| (format!("primitives.{robot}.kind"), &r.kind)),
        );
        for (key, kind) in kinds {
            if let Some(k) = kind
                && k.parse::<dynoflux_primitives::GeneratorKind>().is_err()
            {
                return bad(&key, &format!("unknown kind `{k}` (expected random or time-optimal)"));
            }
        }
        let counts = std::iter::once(("primitives.count".to_owned(), self.primitives.count)).chain(
            self.primitives.robots().into_iter().map(|(robot, r)| (format!("primitives.{robot}.count"), r.count)),
        );
        for (key, count) in counts {
            if count == Some(0) {
                return bad(&key, "must be at least 1");
            }
        }
        for (name, values) in &self.grid {
            let key = format!("grid.{name}");
            if values.is_empty() {
                return bad(&key, "must list at least one value");
            }
            for (i, v) in values.iter().enumerate() {
                let key = format!("{key}[{i}]");
                match (name.as_str(), v) {
                    (GRID_PRIMITIVE_KIND, GridValue::Text(k)) => {
                        if k.parse::<dynoflux_primitives::GeneratorKind>().is_err() {
                            return bad(&key, &format!("unknown kind `{k}` (expected random or time-optimal)"));
                        }
                    }
                    (GRID_PRIMITIVE_KIND, GridValue::Number(_)) => return bad(&key, "must be a kind name"),
                    (GRID_PRIMITIVE_COUNT, GridValue::Number(x)) => {
                        if !(x.fract() == 0.0 && *x >= 1.0) {
                            return bad(&key, &format!("must be a positive whole number, got {x}"));
                        }
                    }
                    (_, GridValue::Number(x)) if !x.is_finite() => return bad(&key, "must be finite"),
                    (_, GridValue::Number(_)) => {}
                    (_, GridValue::Text(_)) => return bad(&key, "must be a number"),
                }
            }
        }
        Ok(())
    }
}

impl PrimitivesEntry {
    /// The per-robot tables that are present, with their robot names.
    pub fn robots(&self) -> Vec<(&'static str, &RobotPrimitives)> {
        [
            ("unicycle1", &self.unicycle1),
            ("unicycle2", &self.unicycle2),
            ("car_with_trailer", &self.car_with_trailer),
            ("planar_rotor", &self.planar_rotor),
        ]
        .into_iter()
        .filter_map(|(n, r)| r.as_ref().map(|r| (n, r)))
        .collect()
    }

    /// The table of `robot` (by name), if present.
    pub fn robot(&self, robot: &str) -> Option<&RobotPrimitives> {
        self.robots().into_iter().find(|(n, _)| *n == robot).map(|(_, r)| r)
    }
}

/// Top-level keys whose value must be `true` or `false`.
const BOOLEAN_KEYS: [&str; 1] = ["stop_at_first_solution"];

/// The error for a [`BOOLEAN_KEYS`] key with another value, if `text` (an
/// experiment file that failed to deserialise) has one: serde's type error
/// would not name the key.
fn non_boolean_key(text: &str, origin: &str) -> Option<BenchError> {
    let table: toml::Table = text.parse().ok()?;
    BOOLEAN_KEYS.iter().find_map(|&key| match table.get(key) {
        Some(v) if !v.is_bool() => Some(BenchError::config(origin, key, format!("must be true or false, got {v}"))),
        _ => None,
    })
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    (line, String::from_utf8_lossy(&before[start..]).chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "name = 'x'\nscenarios = ['a/b']\nplanners = ['p']\nruns = 2\ntime_limit = 5\n";

    #[test]
    fn shipped_profiles_parse() {
        for p in ["quick", "paper"] {
            let (f, _) = ExperimentFile::load(p).unwrap();
            assert_eq!(f.name, p);
            assert!(!f.is_sweep());
        }
    }

    #[test]
    fn shipped_sweeps_parse_and_name_declared_parameters() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
        let mut count = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let (f, _) = ExperimentFile::load(path.to_str().unwrap()).unwrap();
            assert!(f.is_sweep(), "{}", path.display());
            for planner in &f.planners {
                let p = crate::registry::make(planner, false).unwrap();
                for key in f.grid.keys().filter(|k| ![GRID_PRIMITIVE_COUNT, GRID_PRIMITIVE_KIND].contains(&k.as_str()))
                {
                    assert!(p.params().iter().any(|(n, _)| n == key), "{}: {planner} has no `{key}`", path.display());
                }
            }
            count += 1;
        }
        assert!(count >= 6, "the paper's study: kind, density (2), delta, b and f, lambda");
    }

    #[test]
    fn integers_are_numbers_and_seeds_default_to_runs() {
        let f = ExperimentFile::from_toml_str(&format!("{BASE}[params]\nb = 1200\n"), "t.toml").unwrap();
        assert_eq!(f.params["b"], 1200.0);
        assert_eq!(f.seed_list(), vec![0, 1]);
    }

    #[test]
    fn fewer_or_more_runs_of_a_profile_with_seeds_stay_on_its_seeds() {
        let listed = BASE.replace("runs = 2", "seeds = [1000, 1001, 1002]");
        let mut f = ExperimentFile::from_toml_str(&listed, "t.toml").unwrap();
        f.apply(&Overrides { runs: Some(2), ..Overrides::default() }, "t.toml").unwrap();
        assert_eq!(f.seed_list(), vec![1000, 1001]);
        let mut f = ExperimentFile::from_toml_str(&listed, "t.toml").unwrap();
        f.apply(&Overrides { runs: Some(5), ..Overrides::default() }, "t.toml").unwrap();
        assert_eq!(f.seed_list(), vec![1000, 1001, 1002, 1003, 1004]);
        let mut f = ExperimentFile::from_toml_str(BASE, "t.toml").unwrap();
        f.apply(&Overrides { runs: Some(3), ..Overrides::default() }, "t.toml").unwrap();
        assert_eq!(f.seed_list(), vec![0, 1, 2]);
    }

    #[test]
    fn errors_name_the_key() {
        let e =
            ExperimentFile::from_toml_str(&BASE.replace("time_limit = 5", "time_limit = -1"), "t.toml").unwrap_err();
        assert_eq!(e.to_string(), "t.toml: time_limit: must be a positive number of seconds, got -1");
        let e = ExperimentFile::from_toml_str(&format!("{BASE}tiem_limit = 3\n"), "t.toml").unwrap_err();
        assert!(e.to_string().contains("line 6") && e.to_string().contains("unknown field `tiem_limit`"), "{e}");
        let e =
            ExperimentFile::from_toml_str(&format!("{BASE}[grid]\nprimitive_kind = ['fast']\n"), "t.toml").unwrap_err();
        assert!(e.to_string().starts_with("t.toml: grid.primitive_kind[0]: unknown kind `fast`"), "{e}");
        let e = ExperimentFile::from_toml_str(&format!("{BASE}seeds = [1]\n"), "t.toml").unwrap_err();
        assert!(e.to_string().contains("either `runs` or `seeds`"), "{e}");
    }

    #[test]
    fn stop_at_first_solution_is_a_boolean_defaulting_to_false() {
        assert!(!ExperimentFile::from_toml_str(BASE, "t.toml").unwrap().stop_at_first_solution);
        let mut f = ExperimentFile::from_toml_str(&format!("{BASE}stop_at_first_solution = true\n"), "t.toml").unwrap();
        assert!(f.stop_at_first_solution);
        f.apply(&Overrides { stop_at_first_solution: Some(false), ..Overrides::default() }, "t.toml").unwrap();
        assert!(!f.stop_at_first_solution, "the command line overrides the file");
        f.apply(&Overrides::default(), "t.toml").unwrap();
        assert!(!f.stop_at_first_solution, "an unset override keeps the value");

        for (value, shown) in [("'yes'", "\"yes\""), ("1", "1"), ("[true]", "[true]")] {
            let text = format!("{BASE}stop_at_first_solution = {value}\n");
            let e = ExperimentFile::from_toml_str(&text, "t.toml").unwrap_err();
            assert!(matches!(&e, BenchError::Config { key, .. } if key == "stop_at_first_solution"), "{e:?}");
            assert_eq!(e.to_string(), format!("t.toml: stop_at_first_solution: must be true or false, got {shown}"));
        }
    }

    #[test]
    fn planner_overrides_keep_matching_configs() {
        let text = format!("{BASE}[[configs]]\nplanner = 'q'\nlabel = 'q-fast'\nparams = {{ delta = 0.1 }}\n");
        let mut f = ExperimentFile::from_toml_str(&text, "t.toml").unwrap();
        let o = Overrides { planners: Some(vec!["q".into(), "r".into()]), runs: Some(5), ..Overrides::default() };
        f.apply(&o, "t.toml").unwrap();
        assert_eq!(f.planners, vec!["r".to_owned()]);
        assert_eq!(f.configs.len(), 1);
        assert_eq!(f.seed_list().len(), 5);
    }
}
