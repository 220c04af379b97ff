//! Best-cost curves never rise: the quantiles are taken over all runs of a
//! config, unsolved ones as +inf, so each is a quantile of non-increasing
//! step functions. (Over the runs solved so far, the median rose whenever an
//! expensive late solution joined cheap early ones, as seen for
//! naive-db-rrt on car_with_trailer/park: 10 s, then 16.6 s.)

mod common;

use common::{record, runs, solved};
use dynoflux_report::{ReportOptions, build_report, instance_curves, summarize};

/// Three runs: seed 0 solves early and cheap (0.01 s, 10 s), seed 1 later and
/// expensive (0.03 s, 23.2 s), seed 2 last (0.5 s, 30 s) and improves to 8 s at 2 s.
/// Median over the solved runs: 10, 16.6, 23.2, 10 (rises twice). Over all runs
/// (sorted, inf for unsolved; type 7 median = middle of three): 0.01 s [10, inf, inf] -> inf,
/// 0.03 s [10, 23.2, inf] -> 23.2, 0.5 s [10, 23.2, 30] -> 23.2, 2 s [8, 10, 23.2] -> 10.
fn rising_records() -> Vec<dynoflux_records::RunRecord> {
    vec![
        record("car_with_trailer/park", "naive-db-rrt", 0, solved(&[(0.01, 10.0)])),
        record("car_with_trailer/park", "naive-db-rrt", 1, solved(&[(0.03, 23.2)])),
        record("car_with_trailer/park", "naive-db-rrt", 2, solved(&[(0.5, 30.0), (2.0, 8.0)])),
        record("car_with_trailer/park", "kist", 0, solved(&[(1.0, 7.0)])),
        record("car_with_trailer/park", "kist", 1, None),
    ]
}

#[test]
fn the_median_best_cost_never_rises() {
    let runs = runs(&rising_records());
    let summary = summarize(&runs, &[]).unwrap();
    let curves = instance_curves(&runs, &summary.configs);
    let naive = curves[0].configs.iter().find(|c| c.config == "naive-db-rrt").unwrap();
    let medians: Vec<(f64, f64)> = naive.cost.iter().map(|p| (p.t, p.median)).collect();
    assert_eq!(medians, [(0.01, f64::INFINITY), (0.03, 23.2), (0.5, 23.2), (2.0, 10.0)]);
    for config in &curves[0].configs {
        for pair in config.cost.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            assert!(b.median <= a.median && b.q1 <= a.q1 && b.q3 <= a.q3, "{}: {a:?} then {b:?}", config.config);
        }
    }
    // KIST solved one of its two runs: every quartile interpolates towards the unsolved one.
    let kist = curves[0].configs.iter().find(|c| c.config == "kist").unwrap();
    assert!(kist.cost.iter().all(|p| p.median.is_infinite() && p.q1.is_infinite()), "{:?}", kist.cost);
}

#[test]
fn the_cost_chart_draws_only_finite_points_and_says_how() {
    let runs = runs(&rising_records());
    let set = dynoflux_report::RecordSet { records: runs, warnings: Vec::new() };
    let report = build_report(set, None, &ReportOptions { pictures: false, ..ReportOptions::default() }).unwrap();
    let (cost, _) = report.instance_charts(&report.curves[0]);
    let naive = cost.series.iter().find(|s| s.name == "naive-db-rrt").unwrap();
    assert_eq!(naive.points, [(0.01, None), (0.03, Some(23.2)), (0.5, Some(23.2)), (2.0, Some(10.0))]);
    let drawn: Vec<f64> = naive.points.iter().filter_map(|p| p.1).collect();
    assert!(drawn.windows(2).all(|w| w[1] <= w[0]), "{drawn:?}");
    // The band where both quartiles are finite: q3 of three runs interpolates towards the
    // last one, so it is finite only once all three are solved.
    assert_eq!(naive.band.iter().map(|b| b.0).collect::<Vec<_>>(), [0.5, 2.0]);
    let kist = cost.series.iter().find(|s| s.name == "kist").unwrap();
    assert!(kist.points.iter().all(|p| p.1.is_none()) && kist.band.is_empty());
    assert!(cost.y_label.contains("all runs") && cost.note.contains("unsolved = +inf"), "{cost:?}");
    let svg = cost.to_svg();
    assert!(svg.contains("unsolved = +inf") && !svg.contains("inf,") && !svg.contains("NaN"), "{svg}");
}
