//! The OMPL benchmark database: written from records, read back with SQLite
//! (rusqlite) and checked against the records: the tables and columns that
//! OMPL's ompl_benchmark_statistics.py creates and Planner Arena queries,
//! counts, and values.

mod common;

use std::path::Path;

use common::{record, runs, solved};
use dynoflux_report::ompl::{PROGRESS_SAMPLES, write_ompl_db};
use rusqlite::Connection;

fn columns(db: &Connection, table: &str) -> Vec<(String, String)> {
    let mut statement = db.prepare(&format!("PRAGMA table_info({table})")).unwrap();
    statement.query_map([], |row| Ok((row.get(1)?, row.get(2)?))).unwrap().map(Result::unwrap).collect()
}

fn count(db: &Connection, sql: &str) -> i64 {
    db.query_row(sql, [], |row| row.get(0)).unwrap()
}

#[test]
fn records_become_an_ompl_benchmark_database() {
    let records = [
        record("unicycle1/empty", "st-db-rrt", 0, solved(&[(1.0, 12.0), (4.0, 10.0)])),
        record("unicycle1/empty", "st-db-rrt", 1, None),
        record("unicycle1/empty", "kist", 0, solved(&[(2.5, 11.0)])),
        record("unicycle1/wait", "st-db-rrt", 0, solved(&[(6.0, 40.0)])),
    ];
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ompl-db-test");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("benchmark.db");
    std::fs::write(&file, b"an older file is replaced").unwrap();
    let counts = write_ompl_db(&runs(&records), &file).unwrap();
    assert_eq!((counts.experiments, counts.planner_configs, counts.runs), (2, 2, 4));
    assert_eq!(counts.progress, 4 * PROGRESS_SAMPLES);
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["benchmark.db"], "no temporary file is left");

    let db = Connection::open(&file).unwrap();
    // OMPL's tables with OMPL's columns (the ones its script creates), ours after them.
    let experiment_columns: Vec<String> = columns(&db, "experiments").into_iter().map(|c| c.0).collect();
    let ompl = [
        "id",
        "name",
        "totaltime",
        "timelimit",
        "memorylimit",
        "runcount",
        "version",
        "hostname",
        "cpuinfo",
        "date",
        "seed",
        "setup",
    ];
    assert_eq!(experiment_columns[..ompl.len()], ompl);
    assert_eq!(
        columns(&db, "plannerConfigs").iter().map(|c| c.0.as_str()).collect::<Vec<_>>(),
        ["id", "name", "settings"]
    );
    let run_columns = columns(&db, "runs");
    assert_eq!(run_columns[..3].iter().map(|c| c.0.as_str()).collect::<Vec<_>>(), ["id", "experimentid", "plannerid"]);
    for (name, kind) in [
        ("time", "REAL"),
        ("solved", "BOOLEAN"),
        ("best_cost", "REAL"),
        ("solution_length", "REAL"),
        ("status", "ENUM"),
    ] {
        assert!(
            run_columns.contains(&(name.to_owned(), kind.to_owned())),
            "runs.{name} {kind} missing: {run_columns:?}"
        );
    }
    assert_eq!(columns(&db, "progress")[..2].iter().map(|c| c.0.as_str()).collect::<Vec<_>>(), ["runid", "time"]);

    assert_eq!(count(&db, "SELECT count(*) FROM experiments"), 2);
    assert_eq!(count(&db, "SELECT count(*) FROM runs"), 4);
    assert_eq!(count(&db, "SELECT count(*) FROM runs WHERE solved = 1"), 3);
    assert_eq!(count(&db, "SELECT count(*) FROM enums WHERE name = 'status'"), 10);
    let (name, time_limit, run_count, version, date): (String, f64, i64, String, String) = db
        .query_row(
            "SELECT name, timelimit, runcount, version, date FROM experiments WHERE name = 'unicycle1/empty'",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)),
        )
        .unwrap();
    assert_eq!((name.as_str(), time_limit, run_count), ("unicycle1/empty", 10.0, 2), "2 runs of st-db-rrt");
    assert_eq!((version.as_str(), date.as_str()), ("DynoFluxBench abc1234", "2023-11-14 22:13:20"));
    let configs: Vec<(String, String)> = db
        .prepare("SELECT name, settings FROM plannerConfigs ORDER BY id")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(configs[0], ("control_st-db-rrt".to_owned(), "planner = st-db-rrt;delta = 0.3;".to_owned()));

    // The solved st-db-rrt run on unicycle1/empty: values from its record.
    let (time, solved, best, first_time, first_cost, status, states): (f64, bool, f64, f64, f64, i64, i64) = db
        .query_row(
            "SELECT r.time, r.solved, r.best_cost, r.time_first_solution, r.cost_first_solution, r.status, \
             r.graph_states FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id \
             WHERE r.run_id = 'unicycle1/empty|st-db-rrt|0' AND p.name = 'control_st-db-rrt'",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?, r.get(6)?)),
        )
        .unwrap();
    assert_eq!((time, solved, best, first_time, first_cost, status, states), (10.0, true, 10.0, 1.0, 12.0, 6, 42));
    let status_name: String =
        db.query_row("SELECT description FROM enums WHERE name = 'status' AND value = 6", [], |r| r.get(0)).unwrap();
    assert_eq!(status_name, "Exact solution");
    let unsolved: (Option<f64>, i64) = db
        .query_row("SELECT best_cost, status FROM runs WHERE run_id = 'unicycle1/empty|st-db-rrt|1'", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    assert_eq!(unsolved, (None, 4), "no cost, status Timeout");

    // Progress: best cost at 0.1 s steps; null before t_1 = 1, 12 until 4, then 10.
    let progress: Vec<(f64, Option<f64>)> = db
        .prepare(
            "SELECT time, best_cost FROM progress WHERE runid = \
             (SELECT id FROM runs WHERE run_id = 'unicycle1/empty|st-db-rrt|0') ORDER BY time",
        )
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(progress.len(), PROGRESS_SAMPLES);
    for (t, cost) in &progress {
        let expected = if *t < 1.0 - 1e-9 {
            None
        } else if *t < 4.0 - 1e-9 {
            Some(12.0)
        } else {
            Some(10.0)
        };
        assert_eq!(*cost, expected, "at {t}");
    }
    assert_eq!(count(&db, "SELECT count(*) FROM dynoflux_trace"), 2 + 1 + 1, "one row per improvement");
    // The views OMPL's script adds: per config and experiment, the mean of solved.
    let best: f64 = db
        .query_row(
            "SELECT avg_solved FROM bestPlannerConfigsPerExperiment v JOIN plannerConfigs p ON v.plannerid = p.id \
             JOIN experiments e ON v.experimentid = e.id WHERE p.name = 'control_st-db-rrt' AND e.name = 'unicycle1/empty'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(best, 0.5);
}
