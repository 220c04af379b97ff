//! The transcription of the paper's Table II (data/paper_table2.csv) and the
//! "vs paper" view built on it, and the paper's planner order in every table.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{record, runs, solved};
use dynoflux_report::paper::{PAPER_PLANNERS, paper_csv, paper_grid, paper_verdicts_markdown, parse_paper_csv};
use dynoflux_report::table::{TableStyle, table2_grid};
use dynoflux_report::{compare_with_paper, paper_table2, summarize};

/// The `name` of every scenario file under scenarios/ (the suite).
fn suite_names() -> BTreeSet<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut names = BTreeSet::new();
    for robot in std::fs::read_dir(&root).unwrap() {
        for file in std::fs::read_dir(robot.unwrap().path()).unwrap() {
            let path = file.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&path).unwrap();
                let name = text
                    .lines()
                    .find_map(|l| {
                        l.strip_prefix("name").map(|r| r.trim_start_matches([' ', '=']).trim().trim_matches('"'))
                    })
                    .unwrap();
                names.insert(name.to_owned());
            }
        }
    }
    names
}

/// The planner names the planners crate declares (each strategy's
/// `const NAME`, in crates/dynoflux-planners/src/algorithms/), read from
/// its source: a dev-dependency on the planners would change the features
/// of shared dependencies and rebuild polars for the tests.
fn registered_planners() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../dynoflux-planners/src/algorithms");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let source = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        for line in source.lines() {
            if let Some(rest) = line.trim().strip_prefix("const NAME: &'static str = \"") {
                names.push(rest.trim_end_matches("\";").to_owned());
            }
        }
    }
    assert!(names.len() >= 4, "{names:?}");
    names
}

#[test]
fn the_transcription_has_every_cell_of_the_suite_and_registry() {
    let cells = paper_table2().unwrap();
    assert_eq!(cells.len(), 100, "25 instances x 4 planners");
    let suite = suite_names();
    assert_eq!(suite.len(), 25, "{suite:?}");
    let registered = registered_planners();
    let mut seen = BTreeSet::new();
    for (i, cell) in cells.iter().enumerate() {
        assert!(suite.contains(&cell.instance), "{} is not a scenario of scenarios/", cell.instance);
        assert!(registered.contains(&cell.planner), "{} is not a registered planner", cell.planner);
        assert!(
            seen.insert((cell.instance.clone(), cell.planner.clone())),
            "{} / {} twice",
            cell.instance,
            cell.planner
        );
        // Rows 01..25 in order, the planners in the paper's column order.
        assert_eq!(cell.row as usize, i / 4 + 1);
        assert_eq!(cell.planner, PAPER_PLANNERS[i % 4]);
        assert!((0.0..=1.0).contains(&cell.sr), "{cell:?}");
        // Dashes (no c, no t_1) exactly where nothing was solved.
        assert_eq!(cell.cost.is_none(), cell.sr == 0.0, "{cell:?}");
        assert_eq!(cell.t_first.is_none(), cell.sr == 0.0, "{cell:?}");
        for x in cell.cost.into_iter().chain(cell.t_first) {
            assert!(x > 0.0 && x < 200.0, "{cell:?}");
        }
    }
    let instances: BTreeSet<&str> = cells.iter().map(|c| c.instance.as_str()).collect();
    assert_eq!(instances.len(), 25, "every instance of the suite is in the table");
}

/// A few cells against the LaTeX source of Table II, read by hand.
#[test]
fn spot_checks_against_the_paper() {
    let cells = paper_table2().unwrap();
    let cell = |instance: &str, planner: &str| {
        cells.iter().find(|c| c.instance == instance && c.planner == planner).unwrap().clone()
    };
    let c = cell("unicycle1/bugtrap", "st-db-rrt");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (7, Some(32.2), Some(32.3), 1.0));
    let c = cell("unicycle1/wait", "naive-db-rrt");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (8, None, None, 0.0));
    let c = cell("unicycle2/double_revolving_door", "naive-db-rrt");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (12, Some(22.4), Some(0.3), 0.8));
    let c = cell("car_with_trailer/lane_switch", "kist");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (18, Some(28.7), Some(26.9), 0.9));
    let c = cell("planar_rotor/empty", "st-gbrrt");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (21, Some(2.6), Some(94.4), 0.5));
    let c = cell("planar_rotor/elevator", "kist");
    assert_eq!((c.row, c.cost, c.t_first, c.sr), (25, Some(16.9), Some(91.2), 0.8));
}

#[test]
fn a_malformed_transcription_is_an_error_naming_the_line() {
    let good = "row,instance,planner,c,t1,sr\n01,a/b,kist,1.0,,0.5\n";
    let cells = parse_paper_csv(good).unwrap();
    assert_eq!((cells[0].cost, cells[0].t_first, cells[0].sr), (Some(1.0), None, 0.5));
    let error = parse_paper_csv("row,instance,planner,c,t1,sr\n01,a/b,kist,x,1,1\n").unwrap_err();
    assert!(error.to_string().contains(":2: c is \"x\""), "{error}");
    assert!(parse_paper_csv("row,instance\n").is_err());
}

/// Ours on two paper instances: st-db-rrt on unicycle1/empty solves 2 of 3 runs
/// (t_1 1 and 2, c 12 and 16: means 1.5 and 14, medians the same), kist solves
/// 1 of 1 (t_1 3, c 15); a planner the paper does not have is left out.
#[test]
fn ours_beside_the_paper_with_ratios_of_the_means() {
    let records = [
        record("unicycle1/empty", "st-db-rrt", 0, solved(&[(1.0, 12.0)])),
        record("unicycle1/empty", "st-db-rrt", 1, solved(&[(2.0, 18.0), (5.0, 16.0)])),
        record("unicycle1/empty", "st-db-rrt", 2, None),
        record("unicycle1/wait", "kist", 0, solved(&[(3.0, 15.0)])),
        record("unicycle1/empty", "ist-db-rrt", 0, solved(&[(1.0, 11.0)])),
    ];
    let summary = summarize(&runs(&records), &[]).unwrap();
    let rows = compare_with_paper(&summary, &paper_table2().unwrap());
    let keys: Vec<(u32, &str, &str)> =
        rows.iter().map(|r| (r.paper.row, r.ours.scenario.as_str(), r.ours.config.as_str())).collect();
    assert_eq!(keys, [(1, "unicycle1/empty", "st-db-rrt"), (8, "unicycle1/wait", "kist")]);

    // Paper row 01, ST-Db-RRT: c 14.7, t_1 0.5, sr 1.0; row 08, KIST: c 39.1, t_1 32.2, sr 0.7.
    let st = &rows[0];
    assert_eq!((st.ours.successes, st.ours.runs), (2, 3));
    assert!((st.t_first_ratio.unwrap() - 1.5 / 0.5).abs() < 1e-12);
    assert!((st.cost_ratio.unwrap() - 14.0 / 14.7).abs() < 1e-12);
    // Wilson 95 % of 2/3: [0.208, 0.939]; the paper's 1.0 is outside even with its rounding.
    assert!(!st.paper_sr_inside(), "{:?}", st.ours.sr_interval);
    let kist = &rows[1];
    assert!((kist.t_first_ratio.unwrap() - 3.0 / 32.2).abs() < 1e-12);
    assert!((kist.cost_ratio.unwrap() - 15.0 / 39.1).abs() < 1e-12);
    assert!(kist.paper_sr_inside(), "0.7 lies in the Wilson interval of 1/1: {:?}", kist.ours.sr_interval);

    let grid = paper_grid(&rows, TableStyle::default());
    for title in ["t_1 mean ours [s]", "t_1 median ours [s]", "c mean ours [s]", "c median ours [s]"] {
        assert!(grid.header.iter().any(|h| h == title), "{title} missing from {:?}", grid.header);
    }
    assert!(grid.header.iter().any(|h| h == "t_1 mean ours/paper") && grid.header.iter().any(|h| h == "sr paper"));
    let markdown = grid.to_markdown();
    assert!(
        markdown.contains("| 01 | unicycle1/empty | st-db-rrt | 2/3 | 0.67 [0.21, 0.94] | 1.50 | 1.50 | 14.00 | 14.00 | **1.0** | 0.5 | 14.7 | 3.000 | 0.952 |"),
        "{markdown}"
    );
    let csv = paper_csv(&rows);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| first[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(
        (column("paper_row"), column("config"), column("t1_mean"), column("paper_c_mean")),
        ("1", "st-db-rrt", "1.5", "14.7")
    );
    assert_eq!(column("c_mean_ratio").parse::<f64>().unwrap(), 14.0 / 14.7);
}

#[test]
fn tables_follow_the_paper_planner_order_then_the_others() {
    let planners = ["st-gbrrt", "ist-db-rrt", "kist", "st-db-rrt", "naive-db-rrt"];
    let records: Vec<_> = planners.iter().map(|p| record("unicycle1/empty", p, 0, solved(&[(1.0, 12.0)]))).collect();
    let summary = summarize(&runs(&records), &[]).unwrap();
    assert_eq!(summary.configs, ["naive-db-rrt", "st-db-rrt", "kist", "st-gbrrt", "ist-db-rrt"]);
    let grid = table2_grid(&summary, TableStyle::default());
    assert_eq!(grid.header[3], "naive-db-rrt c mean [s]");
    assert_eq!(grid.header[6], "st-db-rrt c mean [s]");
    // Configs asked for first come first, the rest keep the paper's order.
    let summary = summarize(&runs(&records), &["ist-db-rrt".to_owned(), "kist".to_owned()]).unwrap();
    assert_eq!(summary.configs, ["ist-db-rrt", "kist", "naive-db-rrt", "st-db-rrt", "st-gbrrt"]);
}

/// The view in words counts and names the same cells as the table: sr
/// outside the interval on either side, and mean ratios beyond 1.1 x.
#[test]
fn the_verdicts_name_the_instances_above_and_below_the_paper() {
    // Paper row 01 (unicycle1/empty), ST-Db-RRT: c 14.7, t_1 0.5, sr 1.0; KIST: c 15.1, t_1 1.1, sr 1.0.
    // Row 08 (unicycle1/wait), ST-Db-RRT: c 39.4, t_1 2.0, sr 1.0; KIST: c 39.1, t_1 32.2, sr 0.7.
    let mut records = Vec::new();
    for seed in 0..20 {
        // ST-Db-RRT: empty at t_1 0.5 (ratio 1) and c 20 (1.36 x above); wait solved 2 of 20 (below the paper's 1.0).
        records.push(record("unicycle1/empty", "st-db-rrt", seed, solved(&[(0.5, 20.0)])));
        let wait = (seed < 2).then(|| solved(&[(1.0, 39.4)])).flatten();
        records.push(record("unicycle1/wait", "st-db-rrt", seed, wait));
        // KIST: empty at c 15.1 (near), t_1 0.11 (10 x below); wait solved 20/20 (Wilson low 0.84: above
        // the paper's 0.7), t_1 3.22 (10 x below), c 30 (below).
        records.push(record("unicycle1/empty", "kist", seed, solved(&[(0.11, 15.1)])));
        records.push(record("unicycle1/wait", "kist", seed, solved(&[(3.22, 30.0)])));
    }
    let summary = summarize(&runs(&records), &[]).unwrap();
    let rows = compare_with_paper(&summary, &paper_table2().unwrap());
    let text = paper_verdicts_markdown(&rows, &summary.configs);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    let st = lines.iter().find(|l| l.starts_with("- **st-db-rrt** (2 instances)")).expect(&text);
    assert!(st.contains("the paper's inside our interval on 1;"), "{st}");
    assert!(st.contains("ours above the paper's: none; below: 1 (unicycle1/wait)."), "{st}");
    assert!(st.contains("mean t_1 on 2 instances with both solved, median ratio ours/paper 0.75;"), "{st}");
    assert!(st.contains("mean c on 2 instances with both solved, median ratio ours/paper 1.18; more than 1.1 x below the paper's: none; more than 1.1 x above: 1 (unicycle1/empty)."), "{st}");
    let kist = lines.iter().find(|l| l.starts_with("- **kist** (2 instances)")).expect(&text);
    assert!(kist.contains("ours above the paper's: 1 (unicycle1/wait); below: none."), "{kist}");
    assert!(kist.contains("more than 1.1 x below the paper's: 2 (unicycle1/empty, unicycle1/wait); more than 1.1 x above: none. mean c"), "{kist}");
    assert!(kist.contains("mean c on 2 instances with both solved, median ratio ours/paper 0.88; more than 1.1 x below the paper's: 1 (unicycle1/wait); more than 1.1 x above: none."), "{kist}");
    assert_eq!(
        paper_verdicts_markdown(&[], &summary.configs),
        "No cell of these records is in the paper's Table II.\n"
    );
}

#[test]
fn the_combined_view_takes_sr_and_t1_from_the_first_solution_runs_and_c_from_the_anytime_runs() {
    use dynoflux_report::docs::regenerate;
    // The same run ids in both files, as the two published experiments have them.
    let mut first = Vec::new();
    let mut anytime = Vec::new();
    for seed in 0..4 {
        let mut f = record(
            "unicycle1/empty",
            "st-db-rrt",
            seed,
            (seed < 3).then(|| solved(&[(1.0 + seed as f64, 40.0)])).flatten(),
        );
        f.spec.stop_at_first_solution = true;
        first.push(f);
    }
    for (seed, cost) in [(0, 14.0), (1, 16.0)] {
        anytime.push(record("unicycle1/empty", "st-db-rrt", seed, solved(&[(1.0, 30.0), (9.0, cost)])));
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vs-paper-combined-test");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (name, set) in [("first.jsonl", &first), ("anytime.jsonl", &anytime)] {
        std::fs::write(dir.join(name), set.iter().map(|r| r.to_json_line() + "\n").collect::<String>()).unwrap();
    }
    let doc = "<!-- generated: vs-paper-combined first.jsonl anytime.jsonl -->\n<!-- end generated -->\n";
    let text = regenerate(doc, &dir, "t.md").unwrap();
    // 3 of 4 first-solution runs, t_1 mean 2 and median 2; c mean 15 over the two anytime runs; the paper's
    // unicycle1/empty ST-Db-RRT cell: t_1 0.5, c 14.7.
    let row = text.lines().find(|l| l.contains("unicycle1/empty")).unwrap_or_else(|| panic!("{text}"));
    assert!(row.starts_with("| 01 | unicycle1/empty | st-db-rrt | 3/4 | 0.75 ["), "{row}");
    assert!(row.contains("| 2.00 | 2.00 | 15.00 | 15.00 |"), "{row}");
    assert!(row.ends_with(&format!("| {:.3} | {:.3} |", 2.0 / 0.5, 15.0 / 14.7)), "{row}");
    assert!(text.contains("first-solution experiment"), "the note says where each number comes from");
    let words = regenerate(&doc.replace("combined ", "combined-verdicts "), &dir, "t.md").unwrap();
    assert!(words.contains("**st-db-rrt** (1 instance)"), "{words}");

    // The files in the wrong order, or one file, are refused.
    let swapped = doc.replace("first.jsonl anytime.jsonl", "anytime.jsonl first.jsonl");
    let e = regenerate(&swapped, &dir, "t.md").unwrap_err().to_string();
    assert!(e.starts_with("t.md:1:") && e.contains("expects first-solution runs here"), "{e}");
    let one = doc.replace(" anytime.jsonl", "");
    let e = regenerate(&one, &dir, "t.md").unwrap_err().to_string();
    assert!(e.contains("names two records files"), "{e}");
}
