//! Cost over time and success over time per instance and config, from the
//! runs' anytime traces.
//!
//! A run's best cost is a step function of time: `+inf` before t_1 (no
//! solution yet), then the lowest cost found so far (its first solution at
//! `t_first`, then the `trace` improvements), so it never rises. At every
//! time where some run of the config improves, the curve holds the median
//! and the quartiles of the best costs of *all* runs of the config, the
//! unsolved ones counting as `+inf` (linear interpolation,
//! `dynoflux_records::stats::quantile_sorted`). A quantile of non-increasing
//! functions is non-increasing, so the curves never rise; they are infinite
//! (and not drawn) until enough runs are solved: the median once more than
//! half of the runs have a solution, the third quartile once more than
//! three quarters (exactly: once the order statistics it interpolates
//! between are finite).
//! (Taking the median over the runs solved so far instead would rise each
//! time an expensive late solution joins cheap early ones.)
//!
//! The success fraction is the number of runs with `t_first <= t` over all
//! runs. Both are step functions that hold their value until the next
//! point, up to the time limit.

use std::collections::BTreeMap;

use dynoflux_records::stats::quantile_sorted;

use crate::records::Run;

/// The best-cost statistics over all runs of a config at one time; `+inf`
/// while too few runs are solved for the quantile to be finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostPoint {
    /// Time since the run's start [s].
    pub t: f64,
    /// The median best cost [s] (unsolved runs as `+inf`).
    pub median: f64,
    /// The first quartile of the best cost [s] (unsolved runs as `+inf`).
    pub q1: f64,
    /// The third quartile of the best cost [s] (unsolved runs as `+inf`).
    pub q3: f64,
    /// How many runs were solved by `t`.
    pub solved: u32,
}

/// The curves of one config on one instance.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigCurves {
    /// The config label.
    pub config: String,
    /// The number of runs.
    pub runs: u32,
    /// `(t [s], fraction of runs solved by t)`, one point per first solution, in time order.
    pub success: Vec<(f64, f64)>,
    /// The cost statistics at every improvement time, in time order (each
    /// statistic non-increasing in time).
    pub cost: Vec<CostPoint>,
}

/// The curves of all configs on one instance.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceCurves {
    /// The scenario id.
    pub scenario: String,
    /// The largest time limit of the instance's runs [s] (where the curves end).
    pub time_limit: f64,
    /// One entry per config that ran the instance, in the report's config order.
    pub configs: Vec<ConfigCurves>,
}

/// The curves of every instance, in scenario order, configs in `config_order`.
pub fn instance_curves(records: &[Run], config_order: &[String]) -> Vec<InstanceCurves> {
    let mut by_scenario: BTreeMap<&str, Vec<&Run>> = BTreeMap::new();
    for record in records {
        by_scenario.entry(&record.spec().scenario).or_default().push(record);
    }
    by_scenario
        .into_iter()
        .map(|(scenario, runs)| {
            let time_limit = runs.iter().map(|r| r.spec().time_limit).fold(0.0, f64::max);
            let configs = config_order
                .iter()
                .filter_map(|config| {
                    let runs: Vec<&Run> = runs.iter().copied().filter(|r| &r.spec().config == config).collect();
                    (!runs.is_empty()).then(|| config_curves(config, &runs))
                })
                .collect();
            InstanceCurves { scenario: scenario.to_owned(), time_limit, configs }
        })
        .collect()
}

/// A run's improvements `(t, best cost so far)`, in time order, running minimum.
fn best_cost_steps(run: &Run) -> Vec<(f64, f64)> {
    let result = run.result();
    let (Some(t_first), Some(cost_best)) = (result.t_first, result.cost_best) else {
        return Vec::new();
    };
    let mut events = vec![(t_first, result.cost_first.unwrap_or(cost_best))];
    // Trace entries before t_1 would contradict the record; they count from t_1 on.
    events.extend(result.trace.iter().map(|&(t, c)| (t.max(t_first), c)));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = f64::INFINITY;
    let mut steps: Vec<(f64, f64)> = Vec::with_capacity(events.len());
    for (t, cost) in events {
        if cost < best {
            best = cost;
            match steps.last_mut() {
                Some(last) if last.0 == t => last.1 = best,
                _ => steps.push((t, best)),
            }
        }
    }
    steps
}

/// The best cost of a run at time `t`: `+inf` before its first solution.
fn cost_at(steps: &[(f64, f64)], t: f64) -> f64 {
    let count = steps.partition_point(|&(time, _)| time <= t);
    count.checked_sub(1).map_or(f64::INFINITY, |i| steps[i].1)
}

fn config_curves(config: &str, runs: &[&Run]) -> ConfigCurves {
    let total = runs.len() as u32;
    let steps: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| best_cost_steps(r)).collect();

    let mut firsts: Vec<f64> = steps.iter().filter_map(|s| s.first().map(|&(t, _)| t)).collect();
    firsts.sort_by(f64::total_cmp);
    let mut success: Vec<(f64, f64)> = Vec::new();
    for (k, &t) in firsts.iter().enumerate() {
        let fraction = (k + 1) as f64 / f64::from(total);
        match success.last_mut() {
            Some(last) if last.0 == t => last.1 = fraction,
            _ => success.push((t, fraction)),
        }
    }

    let mut times: Vec<f64> = steps.iter().flatten().map(|&(t, _)| t).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let cost = times
        .into_iter()
        .map(|t| {
            let mut costs: Vec<f64> = steps.iter().map(|s| cost_at(s, t)).collect();
            costs.sort_by(f64::total_cmp);
            let q = |p| quantile_sorted(&costs, p).unwrap_or(f64::INFINITY);
            CostPoint {
                t,
                median: q(0.5),
                q1: q(0.25),
                q3: q(0.75),
                solved: costs.iter().filter(|c| c.is_finite()).count() as u32,
            }
        })
        .collect();
    ConfigCurves { config: config.to_owned(), runs: total, success, cost }
}
