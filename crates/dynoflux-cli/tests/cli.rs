//! The `dynoflux` binary: exit code 0 for valid input, 1 for invalid input,
//! 2 for usage errors, and what each subcommand prints or writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use dynoflux_scenario::{Scenario, Trajectory};

const BIN: &str = env!("CARGO_BIN_EXE_dynoflux");

fn reference(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/dynobench")).join(name)
}

/// A fresh scratch folder for one test, removed when dropped.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(test: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("dynoflux-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn code(out: &Output) -> i32 {
    out.status.code().expect("exited normally (no signal, no panic abort)")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const VALID: &str = "name = 'cli/valid'\ndescription = 'corridor'\nrobot = 'unicycle1'\nstart = [1.0, 2.0, 0.0]\n\
                     goal = [3.0, 2.0, 0.0]\n[world]\nmin = [0.0, 0.0]\nmax = [10.0, 4.0]\n\
                     [[obstacles]]\nshape = { box = [0.5, 0.5] }\npose = [5.0, 3.5, 0.0]\n\
                     motion = { sine = { axis = [0.0, 1.0], amplitude = 1.0, period = 6.0 } }\n";

/// Writes the valid corridor scenario and a straight trajectory to its goal.
fn corridor(dir: &Path) -> (PathBuf, PathBuf) {
    let scenario_path = dir.join("valid.toml");
    std::fs::write(&scenario_path, VALID).unwrap();
    let scenario = Scenario::load(&scenario_path).unwrap();
    let controls = vec![vec![0.5, 0.0]; 40];
    let flat: Vec<f64> = controls.iter().flatten().copied().collect();
    let states = scenario.model().rollout(scenario.start(), &flat).chunks(3).map(|c| c.to_vec()).collect();
    let traj = Trajectory::new(scenario.robot(), states, controls);
    let traj_path = dir.join("straight.json");
    traj.save(&traj_path).unwrap();
    (scenario_path, traj_path)
}

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    assert_eq!(code(&run(&[])), 2);
    assert_eq!(code(&run(&["fly"])), 2);
    assert_eq!(code(&run(&["scenario", "check"])), 2, "at least one file is required");
    assert_eq!(code(&run(&["verify", "only-one-arg.toml"])), 2);
    assert_eq!(code(&run(&["render", "x.toml"])), 2, "-o is required");
    assert_eq!(code(&run(&["render", "x.toml", "-o", "x.svg", "--times", "1,nan"])), 2);
    assert_eq!(code(&run(&["scenario", "import-dynobench", "p.yaml", "-o", "x.toml", "--goal-tolerance", "-1"])), 2);
    let help = run(&["--help"]);
    assert_eq!(code(&help), 0);
    assert!(stdout(&help).contains("verify"));
}

#[test]
fn scenario_check_exits_0_only_if_all_files_are_valid() {
    let dir = scratch("check");
    let (valid, _) = corridor(&dir);
    let out = run(&["scenario", "check", s(&valid)]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert!(stdout(&out).starts_with("ok "), "{}", stdout(&out));

    let invalid = dir.join("invalid.toml");
    std::fs::write(&invalid, VALID.replace("start = [1.0, 2.0, 0.0]", "start = [1.0, 2.0]")).unwrap();
    let out = run(&["scenario", "check", s(&valid), s(&invalid)]);
    assert_eq!(code(&out), 1);
    let text = stdout(&out);
    assert_eq!(text.lines().count(), 2, "one line per file: {text}");
    assert!(text.lines().nth(1).unwrap().contains("invalid.toml:4:9: start: must have 3 entries"), "{text}");

    let missing = dir.join("missing.toml");
    assert_eq!(code(&run(&["scenario", "check", s(&missing)])), 1);
}

#[test]
fn scenario_check_verifies_a_named_witness() {
    let dir = scratch("witness");
    let (_, traj) = corridor(&dir);
    let with_witness = dir.join("with_witness.toml");
    let name = traj.file_name().unwrap().to_str().unwrap();
    std::fs::write(&with_witness, VALID.replace("robot =", &format!("witness = '{name}'\nrobot ="))).unwrap();
    let out = run(&["scenario", "check", s(&with_witness)]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    assert!(stdout(&out).contains("witness ok"), "{}", stdout(&out));

    let far_goal = dir.join("far_goal.toml");
    std::fs::write(
        &far_goal,
        VALID.replace("robot =", &format!("witness = '{name}'\nrobot =")).replace("goal = [3.0", "goal = [6.0"),
    )
    .unwrap();
    let out = run(&["scenario", "check", s(&far_goal)]);
    assert_eq!(code(&out), 1);
    assert!(stdout(&out).contains("goal distance"), "{}", stdout(&out));
}

#[test]
fn import_then_verify_the_reference_solution() {
    let dir = scratch("import");
    let toml = dir.join("bugtrap.toml");
    let problem = reference("unicycle1_v0__bugtrap_0__problem.yaml");
    let out = run(&["scenario", "import-dynobench", s(&problem), "-o", s(&toml), "--goal-tolerance", "0.25"]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let scenario = Scenario::load(&toml).unwrap();
    assert_eq!(scenario.goal_tolerance(), 0.25);
    assert_eq!(scenario.world().obstacles().len(), 5);

    let solution = reference("unicycle1_v0__bugtrap_0__solution.yaml");
    let out = run(&["verify", s(&toml), s(&solution)]);
    assert_eq!(code(&out), 0, "{}", stdout(&out));
    let text = stdout(&out);
    for measure in
        ["max dynamics defect", "goal distance", "max penetration at sub-steps", "max state violation", "cost error"]
    {
        assert!(text.contains(measure), "{measure} missing in:\n{text}");
    }
    assert!(text.trim_end().ends_with("VALID"));

    let bad_yaml = dir.join("bad.yaml");
    std::fs::write(&bad_yaml, "environment: [unclosed").unwrap();
    let out = run(&["scenario", "import-dynobench", s(&bad_yaml), "-o", s(&dir.join("bad.toml"))]);
    assert_eq!(code(&out), 1);
    assert!(stderr(&out).contains("bad.yaml"), "{}", stderr(&out));
    assert!(!dir.join("bad.toml").exists());
}

#[test]
fn verify_exits_1_for_an_invalid_trajectory() {
    let dir = scratch("verify");
    let (scenario, traj_path) = corridor(&dir);
    assert_eq!(code(&run(&["verify", s(&scenario), s(&traj_path)])), 0);
    let mut traj = Trajectory::load(&traj_path).unwrap();
    traj.states[20][0] += 0.1;
    let moved = dir.join("moved.json");
    traj.save(&moved).unwrap();
    let out = run(&["verify", s(&scenario), s(&moved)]);
    assert_eq!(code(&out), 1);
    assert!(stdout(&out).contains("INVALID"));
    assert!(stdout(&out).contains("FAIL"));

    let garbage = dir.join("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    let out = run(&["verify", s(&scenario), s(&garbage)]);
    assert_eq!(code(&out), 1);
    assert!(stderr(&out).contains("garbage.json"), "{}", stderr(&out));
}

#[test]
fn render_writes_an_svg() {
    let dir = scratch("render");
    let (scenario, traj) = corridor(&dir);
    let svg = dir.join("out.svg");
    let out = run(&["render", s(&scenario), "--trajectory", s(&traj), "--times", "0,1.5,3", "-o", s(&svg)]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains("t = 1.5 s"));
    assert_eq!(text.matches("<g id=\"panel").count(), 3);

    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "name = ").unwrap();
    assert_eq!(code(&run(&["render", s(&broken), "-o", s(&dir.join("b.svg"))])), 1);
}
