//! The run matrix: an experiment file resolved against the repository into
//! scenarios x planner configurations x seeds, in a fixed order.
//!
//! Resolution checks everything a run would otherwise fail on late: every
//! scenario file loads, every planner exists and accepts its parameters,
//! every primitive file exists and is for its robot. So a typo stops the
//! experiment before the first run, with the file and key named.
//!
//! Matrix order (what `index` counts and `--shard k/N` slices): seeds
//! outermost, then scenarios (sorted matches, in pattern order), then
//! configurations (file order, grid points in key order). Seeds outermost
//! makes an interrupted experiment a balanced subset: every cell has runs.
//! The seed of a run is its seed index `i`: `ChaCha8Rng::seed_from_u64(i)`.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;
use std::str::FromStr;

use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::GeneratorKind;
use dynoflux_scenario::Scenario;

use crate::error::BenchError;
use crate::primitive_files::{PrimitiveRequest, PrimitiveUse, resolve_primitives};
use crate::profile::{ExperimentFile, GRID_PRIMITIVE_COUNT, GRID_PRIMITIVE_KIND, GridValue};
pub use crate::record::trajectory_file;
use crate::record::{RunSpec, TagValue, run_id};
use crate::registry;
use crate::select::select_files;

/// How to resolve an experiment file.
#[derive(Clone, Copy, Debug)]
pub struct ResolveOptions<'a> {
    /// The repository root: scenario globs and primitive paths start here.
    pub root: &'a Path,
    /// Offer the built-in test planners (`test-*`).
    pub test_planners: bool,
}

/// One scenario of the matrix.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioEntry {
    /// File relative to the root.
    pub file: String,
    /// The scenario's `name`.
    pub name: String,
    /// Source hash of the file.
    pub hash: String,
    /// Robot.
    pub robot: RobotKind,
}

/// One planner configuration of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Label (unique in the experiment, no `|`).
    pub label: String,
    /// Planner name.
    pub planner: String,
    /// Every parameter value, after overrides.
    pub params: BTreeMap<String, f64>,
    /// Swept values (sweeps only).
    pub tags: BTreeMap<String, TagValue>,
    /// Primitives per robot (for the robots of the experiment's scenarios).
    pub primitives: BTreeMap<RobotKind, PrimitiveUse>,
}

/// A resolved experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// Name (the results folder).
    pub name: String,
    /// The profile or sweep file it came from.
    pub origin: String,
    /// Scenarios, in matrix order.
    pub scenarios: Vec<ScenarioEntry>,
    /// Configurations, in matrix order.
    pub configs: Vec<Config>,
    /// Seed indices, in matrix order.
    pub seeds: Vec<u64>,
    /// Wall-clock limit per run [s].
    pub time_limit: f64,
    /// Iteration limit per run.
    pub iteration_limit: Option<u64>,
    /// Whether each run ends at its first solution.
    pub stop_at_first_solution: bool,
    /// Parallel runs (0: all cores).
    pub jobs: usize,
    /// Whether it is a sweep.
    pub sweep: bool,
}

/// Everything a worker needs to make one run: the record's fixed part (the
/// shared [`RunSpec`]). The worker saves the best trajectory at
/// [`RunSpec::trajectory_file`], below the output folder.
pub type RunPlan = RunSpec;

/// `--shard k/N`: the runs whose matrix index `i` has `i % N == k - 1`
/// (`k` from 1 to `N`, as Slurm array indices usually are).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 1.
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// Whether the run with matrix index `index` belongs to this shard.
    pub fn contains(&self, index: u64) -> bool {
        index % self.n == self.k - 1
    }
}

impl FromStr for Shard {
    type Err = BenchError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || BenchError::config("command line", "--shard", format!("`{s}` is not k/N with 1 <= k <= N"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// A configuration before resolution: planner, label, overrides in order,
/// tags and the primitive overrides of a grid point.
struct Draft {
    planner: String,
    label: Option<String>,
    overrides: Vec<(String, f64, String)>,
    tags: BTreeMap<String, TagValue>,
    kind: Option<GeneratorKind>,
    count: Option<usize>,
}

/// Resolves `file` (from `origin`) into an experiment.
pub fn resolve(file: &ExperimentFile, origin: &str, opts: ResolveOptions<'_>) -> Result<Experiment, BenchError> {
    let root = opts.root;
    let scenarios = load_scenarios(root, file, origin)?;
    let drafts = drafts(file);
    let mut robots: Vec<RobotKind> = scenarios.iter().map(|s| s.robot).collect();
    robots.sort();
    robots.dedup();
    let mut cache: HashMap<(RobotKind, PrimitiveRequest), PrimitiveUse> = HashMap::new();
    let mut configs: Vec<Config> = Vec::new();
    for d in drafts {
        let mut planner = registry::make(&d.planner, opts.test_planners)
            .map_err(|e| BenchError::config(origin, "planners", e.to_string()))?;
        for (name, value, key) in &d.overrides {
            planner.set_param(name, *value).map_err(|e| BenchError::config(origin, key.clone(), e.to_string()))?;
        }
        let params: BTreeMap<String, f64> = planner.params().iter().map(|(n, v)| (n.to_owned(), v)).collect();
        let label = d.label.clone().unwrap_or_else(|| default_label(&d));
        if label.contains('|') {
            return Err(BenchError::config(origin, "configs", format!("label `{label}` must not contain `|`")));
        }
        if configs.iter().any(|c| c.label == label) {
            return Err(BenchError::config(origin, "configs", format!("two configurations have the label `{label}`")));
        }
        let mut primitives = BTreeMap::new();
        for &robot in &robots {
            let request = primitive_request(file, robot, &d);
            let key = (robot, request.clone());
            let used = match cache.get(&key) {
                Some(u) => u.clone(),
                None => {
                    let u = resolve_primitives(root, robot, &request, origin)?;
                    cache.insert(key, u.clone());
                    u
                }
            };
            primitives.insert(robot, used);
        }
        configs.push(Config { label, planner: d.planner.clone(), params, tags: d.tags.clone(), primitives });
    }
    Ok(Experiment {
        name: file.name.clone(),
        origin: origin.to_owned(),
        scenarios,
        configs,
        seeds: file.seed_list(),
        time_limit: file.time_limit,
        iteration_limit: file.iteration_limit,
        stop_at_first_solution: file.stop_at_first_solution,
        jobs: file.jobs.unwrap_or(0),
        sweep: file.is_sweep(),
    })
}

fn load_scenarios(root: &Path, file: &ExperimentFile, origin: &str) -> Result<Vec<ScenarioEntry>, BenchError> {
    let files = select_files(root, &file.scenarios, origin, "scenarios")?;
    let mut out: Vec<ScenarioEntry> = Vec::new();
    for f in files {
        let s = Scenario::load(&root.join(&f))?;
        if let Some(other) = out.iter().find(|e| e.name == s.name()) {
            return Err(BenchError::config(
                origin,
                "scenarios",
                format!("{} and {f} have the same name `{}`", other.file, s.name()),
            ));
        }
        if s.name().contains('|') {
            return Err(BenchError::config(origin, "scenarios", format!("{f}: name `{}` contains `|`", s.name())));
        }
        out.push(ScenarioEntry {
            file: f,
            name: s.name().to_owned(),
            hash: s.source_hash().to_owned(),
            robot: s.robot(),
        });
    }
    Ok(out)
}

/// The configurations of the file: planners (with `all` expanded), then
/// `[[configs]]`, each with the file's `[params]` first, then its own; for a
/// sweep, each of those times every grid point.
fn drafts(file: &ExperimentFile) -> Vec<Draft> {
    let base_params = |own: &BTreeMap<String, f64>, prefix: &str| {
        let mut o: Vec<(String, f64, String)> =
            file.params.iter().map(|(n, v)| (n.clone(), *v, format!("params.{n}"))).collect();
        o.extend(own.iter().map(|(n, v)| (n.clone(), *v, format!("{prefix}.{n}"))));
        o
    };
    let mut bases: Vec<Draft> = Vec::new();
    for name in &file.planners {
        let names: Vec<String> = if name == "all" {
            dynoflux_planners::planner_names().iter().map(|s| (*s).to_owned()).collect()
        } else {
            vec![name.clone()]
        };
        for n in names {
            if bases.iter().any(|b| b.planner == n && b.label.is_none()) {
                continue;
            }
            bases.push(Draft {
                planner: n,
                label: None,
                overrides: base_params(&BTreeMap::new(), "params"),
                tags: BTreeMap::new(),
                kind: None,
                count: None,
            });
        }
    }
    for (i, c) in file.configs.iter().enumerate() {
        bases.push(Draft {
            planner: c.planner.clone(),
            label: c.label.clone(),
            overrides: base_params(&c.params, &format!("configs[{i}].params")),
            tags: BTreeMap::new(),
            kind: None,
            count: None,
        });
    }
    if file.grid.is_empty() {
        return bases;
    }
    let points = grid_points(&file.grid);
    let mut out = Vec::new();
    for b in &bases {
        for point in &points {
            let mut d = Draft {
                planner: b.planner.clone(),
                label: None,
                overrides: b.overrides.clone(),
                tags: BTreeMap::new(),
                kind: None,
                count: None,
            };
            for (name, value) in point {
                d.tags.insert(name.clone(), TagValue::from(value));
                match (name.as_str(), value) {
                    (GRID_PRIMITIVE_KIND, GridValue::Text(k)) => d.kind = k.parse().ok(),
                    (GRID_PRIMITIVE_COUNT, GridValue::Number(x)) => d.count = Some(*x as usize),
                    (_, GridValue::Number(x)) => d.overrides.push((name.clone(), *x, format!("grid.{name}"))),
                    (_, GridValue::Text(_)) => {}
                }
            }
            let base_label = b.label.clone().unwrap_or_else(|| default_label(b));
            let tags: Vec<String> = point.iter().map(|(n, v)| format!("{n}={}", TagValue::from(v))).collect();
            d.label = Some(format!("{base_label}[{}]", tags.join(",")));
            out.push(d);
        }
    }
    out
}

/// The Cartesian product of the grid, keys in sorted order, the last key
/// varying fastest.
fn grid_points(grid: &BTreeMap<String, Vec<GridValue>>) -> Vec<Vec<(String, GridValue)>> {
    let mut points: Vec<Vec<(String, GridValue)>> = vec![Vec::new()];
    for (name, values) in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((name.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
}

/// `planner` or `planner[name=value,...]` for its own overrides (those
/// beyond the file's common `[params]`).
fn default_label(d: &Draft) -> String {
    let own: Vec<String> =
        d.overrides.iter().filter(|(_, _, k)| !k.starts_with("params.")).map(|(n, v, _)| format!("{n}={v}")).collect();
    if own.is_empty() { d.planner.clone() } else { format!("{}[{}]", d.planner, own.join(",")) }
}

fn primitive_request(file: &ExperimentFile, robot: RobotKind, d: &Draft) -> PrimitiveRequest {
    let per = file.primitives.robot(robot.name());
    let parse_kind = |k: &Option<String>| k.as_ref().and_then(|k| k.parse::<GeneratorKind>().ok());
    let kind = d.kind.or(per.and_then(|r| parse_kind(&r.kind))).or(parse_kind(&file.primitives.kind));
    let count = d.count.or(per.and_then(|r| r.count)).or(file.primitives.count);
    // A grid over kind or count overrides an explicit file.
    let path = if d.kind.is_some() || d.count.is_some() { None } else { per.and_then(|r| r.path.clone()) };
    PrimitiveRequest { kind, count, path }
}

impl Experiment {
    /// Every run, in matrix order.
    pub fn plans(&self) -> Vec<RunPlan> {
        let mut out = Vec::with_capacity(self.seeds.len() * self.scenarios.len() * self.configs.len());
        for &seed in &self.seeds {
            for s in &self.scenarios {
                for c in &self.configs {
                    let id = run_id(&s.name, &c.label, seed);
                    let prim = &c.primitives[&s.robot];
                    out.push(RunPlan {
                        experiment: self.name.clone(),
                        index: out.len() as u64,
                        run_id: id,
                        scenario: s.name.clone(),
                        scenario_file: s.file.clone(),
                        scenario_hash: s.hash.clone(),
                        robot: s.robot.name().to_owned(),
                        planner: c.planner.clone(),
                        config: c.label.clone(),
                        params: c.params.clone(),
                        tags: c.tags.clone(),
                        primitives: prim.path.clone(),
                        primitive_count: prim.count as u64,
                        primitives_hash: prim.hash.clone(),
                        seed,
                        time_limit: self.time_limit,
                        iteration_limit: self.iteration_limit,
                        stop_at_first_solution: self.stop_at_first_solution,
                    });
                }
            }
        }
        out
    }

    /// Number of runs of the full matrix.
    pub fn len(&self) -> usize {
        self.seeds.len() * self.scenarios.len() * self.configs.len()
    }

    /// Whether the matrix is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_indices() {
        let shards: Vec<Shard> = (1..=3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 0..30 {
            assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
        }
        for bad in ["0/3", "4/3", "1/0", "x", "1/2/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn grid_points_are_the_product_in_key_order() {
        let grid = BTreeMap::from([
            ("b".to_owned(), vec![GridValue::Number(1.0), GridValue::Number(2.0)]),
            ("a".to_owned(), vec![GridValue::Text("x".into()), GridValue::Text("y".into())]),
        ]);
        let p = grid_points(&grid);
        assert_eq!(p.len(), 4);
        assert_eq!(p[1], vec![("a".to_owned(), GridValue::Text("x".into())), ("b".to_owned(), GridValue::Number(2.0))]);
    }

    #[test]
    fn trajectory_files_are_safe_and_distinct() {
        let a = trajectory_file("unicycle1/wait|st-db-rrt[delta=0.2]|3");
        assert!(a.starts_with("trajectories/unicycle1_wait_st-db-rrt_delta=0.2__3-"), "{a}");
        assert_ne!(trajectory_file("a/b|c|0"), trajectory_file("a_b|c|0"));
    }
}
