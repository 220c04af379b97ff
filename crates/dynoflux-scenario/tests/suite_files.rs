//! Every scenario file under scenarios/ (if any exist) loads and validates,
//! its witness (if it names one) passes the checker, and its picture is a
//! well-formed SVG; so does every room of ours under tests/scenarios (the
//! tests' rooms and the tuning rooms). Also the SVG of a scenario with a
//! trajectory.

use std::path::{Path, PathBuf};

use dynoflux_scenario::{Scenario, Trajectory, check, render_svg};

fn scenario_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            scenario_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml")
            && !path.file_name().unwrap().to_string_lossy().contains(".witness.")
        {
            out.push(path);
        }
    }
}

/// Parses `svg` as XML and checks the parts the renderer promises.
fn assert_well_formed_svg(svg: &str, panels: usize, what: &str) {
    assert!(svg.starts_with("<svg"), "{what}: does not start with <svg");
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("{what}: not well-formed XML: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let groups =
        root.children().filter(|n| n.has_tag_name("g") && n.attribute("id").is_some_and(|i| i.starts_with("panel")));
    assert_eq!(groups.count(), panels, "{what}: panel count");
    let labels: Vec<String> = root
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::to_owned))
        .filter(|t| t.starts_with("t = ") && t.ends_with(" s"))
        .collect();
    assert_eq!(labels.len(), panels, "{what}: time labels {labels:?}");
}

/// Loads the scenario at `path`, checks that its name is not in `names`
/// yet (and adds it), and that its picture is a well-formed SVG.
fn load_and_render(path: &Path, names: &mut std::collections::HashSet<String>) -> Scenario {
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    assert!(names.insert(scenario.name().to_owned()), "{}: duplicate name {}", path.display(), scenario.name());
    assert_well_formed_svg(&render_svg(&scenario, None, &[]), 4, &path.display().to_string());
    scenario
}

#[test]
fn every_suite_file_loads_and_renders() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let mut files = Vec::new();
    scenario_files(&root, &mut files);
    files.sort();
    let mut names = std::collections::HashSet::new();
    for path in &files {
        let scenario = load_and_render(path, &mut names);
        if let Some(w) = scenario.witness_path() {
            let traj = Trajectory::load(w).unwrap_or_else(|e| panic!("{e}"));
            let report = check(&scenario, &traj);
            assert!(report.is_valid(), "{}: witness {}:\n{report}", path.display(), w.display());
            let svg = render_svg(&scenario, Some(&traj), &[]);
            assert_well_formed_svg(&svg, 4, &w.display().to_string());
        }
    }
    eprintln!("checked {} scenario files", files.len());
}

#[test]
fn every_room_under_tests_loads_and_renders() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/scenarios"));
    let mut files = Vec::new();
    scenario_files(&root, &mut files);
    assert!(files.len() >= 5, "only {} rooms under {}", files.len(), root.display());
    let mut names = std::collections::HashSet::new();
    for path in &files {
        let scenario = load_and_render(path, &mut names);
        assert!(
            scenario.name().starts_with("tests/"),
            "{}: name {} is not under tests/",
            path.display(),
            scenario.name()
        );
    }
}

#[test]
fn a_picture_with_a_trajectory_is_well_formed() {
    let text = "name = 'test/<&>'\ndescription = 'drawing'\nrobot = 'car_with_trailer'\nstart = [1.0, 2.0, 0.0, 0.0]\n\
                goal = [3.0, 2.0, 0.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [10.0, 4.0]\n\
                [[obstacles]]\nshape = { circle = 0.3 }\npose = [5.0, 1.0, 0.0]\n\
                [[obstacles]]\nshape = { polygon = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]] }\npose = [7.0, 3.0, 0.5]\n\
                motion = { sine = { axis = [1.0, 0.0], amplitude = 1.0, period = 5.0 } }\n";
    let scenario = Scenario::from_toml_str(text, "draw.toml").unwrap();
    let model = scenario.model();
    let controls = vec![vec![0.5, 0.0]; 40];
    let flat: Vec<f64> = controls.iter().flatten().copied().collect();
    let states = model.rollout(scenario.start(), &flat).chunks(4).map(|c| c.to_vec()).collect();
    let traj = Trajectory::new(scenario.robot(), states, controls);
    let svg = render_svg(&scenario, Some(&traj), &[0.0, 1.0, 2.5]);
    assert_well_formed_svg(&svg, 3, "car picture");
    assert!(svg.contains("test/&lt;&amp;&gt;"), "the title is escaped");
    assert!(svg.contains("<circle"), "circles are drawn as circles");
    assert!(svg.contains("t = 2.5 s"));
    // Default times for a 4 s trajectory.
    let svg = render_svg(&scenario, Some(&traj), &[]);
    assert!(svg.contains("t = 4 s") && svg.contains("t = 1.33 s"), "default times");
}
