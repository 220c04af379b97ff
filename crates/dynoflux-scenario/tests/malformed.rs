//! Malformed scenario files: each gives its intended error (key path and
//! reason), none panics; random bytes and random mutations of a valid file
//! never panic the loader (seeded, bounded loops).

use dynoflux_dynamics::random::{index, unit};
use dynoflux_scenario::{ErrorKind, Scenario, render_svg};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const VALID: &str = r#"name = "test/base"
description = "base case for the malformed table"
robot = "unicycle1"
start = [1.0, 1.0, 0.0]
goal = [9.0, 5.0, 0.0]
goal_tolerance = 0.3

[world]
min = [0.0, 0.0]
max = [10.0, 6.0]

[[obstacles]]
shape = { box = [0.2, 3.2] }
pose = [4.5, 3.0, 0.0]

[[obstacles]]
shape = { box = [1.6, 0.15] }
pose = [5.0, 3.0, 0.0]
motion = { rotate = { pivot = [5.0, 3.0], omega = 0.4 } }

[[obstacles]]
shape = { box = [1.0, 0.3] }
motion = { waypoints = { times = [0.0, 8.0, 16.0], poses = [[3,1,0],[3,5,0],[3,1,0]], after = "loop" } }

[[obstacles]]
shape = { circle = 0.3 }
pose = [7.0, 1.0, 0.0]
motion = { sine = { axis = [0.0, 1.0], amplitude = 0.5, period = 4.0 } }

[[obstacles]]
shape = { polygon = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]] }
pose = [8.0, 4.0, 0.0]
motion = { linear = { velocity = [0.1, 0.0] } }
"#;

/// `VALID` with the first occurrence of `from` replaced by `to` (which must exist).
fn with(from: &str, to: &str) -> String {
    assert!(VALID.contains(from), "test case pattern `{from}` not in the base file");
    VALID.replacen(from, to, 1)
}

#[test]
fn the_base_file_is_valid() {
    let s = Scenario::from_toml_str(VALID, "base.toml").unwrap();
    assert_eq!(s.world().obstacles().len(), 5);
    assert_eq!(s.source_hash().len(), 16);
}

#[test]
fn each_malformed_file_gives_its_error() {
    // (what, file text, expected key (exact), substrings of the reason)
    let cases: Vec<(&str, String, &str, &[&str])> = vec![
        ("unknown robot", with("\"unicycle1\"", "\"bicycle\""), "robot", &["unknown robot `bicycle`"]),
        ("wrong type", with("goal_tolerance = 0.3", "goal_tolerance = \"0.3\""), "goal_tolerance", &["invalid type"]),
        (
            "unknown top-level key",
            with("goal_tolerance = 0.3", "goal_tolerance = 0.3\ncolour = 1"),
            "colour",
            &["unknown field `colour`"],
        ),
        (
            "unknown obstacle key",
            with("pose = [4.5, 3.0, 0.0]", "pose = [4.5, 3.0, 0.0]\nspeed = 1.0"),
            "obstacles[0].speed",
            &["unknown field `speed`"],
        ),
        (
            "short start",
            with("start = [1.0, 1.0, 0.0]", "start = [1.0, 1.0]"),
            "start",
            &["must have 3 entries", "got 2"],
        ),
        ("long goal", with("goal = [9.0, 5.0, 0.0]", "goal = [9.0, 5.0, 0.0, 0.0]"), "goal", &["must have 3 entries"]),
        ("NaN", with("start = [1.0, 1.0, 0.0]", "start = [1.0, nan, 0.0]"), "start[1]", &["must be finite", "NaN"]),
        ("inf", with("omega = 0.4", "omega = inf"), "obstacles[1].motion.rotate.omega", &["must be finite", "inf"]),
        (
            "empty polygon",
            with("polygon = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]]", "polygon = []"),
            "obstacles[4].shape.polygon",
            &["at least 3"],
        ),
        (
            "clockwise polygon",
            with("polygon = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]]", "polygon = [[0.0, 0.0], [0.0, 0.5], [0.5, 0.0]]"),
            "obstacles[4].shape.polygon",
            &["counter-clockwise"],
        ),
        (
            "decreasing times",
            with("times = [0.0, 8.0, 16.0]", "times = [0.0, 8.0, 6.0]"),
            "obstacles[2].motion.waypoints.times",
            &["strictly increasing", "times[2] = 6"],
        ),
        (
            "negative first time",
            with("times = [0.0, 8.0, 16.0]", "times = [-1.0, 8.0, 16.0]"),
            "obstacles[2].motion.waypoints.times",
            &[">= 0"],
        ),
        (
            "times and poses differ",
            with("[[3,1,0],[3,5,0],[3,1,0]]", "[[3,1,0],[3,5,0]]"),
            "obstacles[2].motion.waypoints.poses",
            &["as many entries as times"],
        ),
        (
            "short waypoint pose",
            with("[[3,1,0],[3,5,0],[3,1,0]]", "[[3,1,0],[3,5],[3,1,0]]"),
            "obstacles[2].motion.waypoints.poses[1]",
            &["must have 3 entries"],
        ),
        (
            "waypoints with a pose",
            with("shape = { box = [1.0, 0.3] }", "shape = { box = [1.0, 0.3] }\npose = [3.0, 1.0, 0.0]"),
            "obstacles[2].pose",
            &["left out"],
        ),
        (
            "bad after",
            with("after = \"loop\"", "after = \"forever\""),
            "obstacles[2].motion.waypoints.after",
            &["unknown variant `forever`"],
        ),
        ("missing static pose", with("pose = [4.5, 3.0, 0.0]\n", ""), "obstacles[0].pose", &["required for static"]),
        (
            "short pose",
            with("pose = [4.5, 3.0, 0.0]", "pose = [4.5, 3.0]"),
            "obstacles[0].pose",
            &["must have 3 entries"],
        ),
        (
            "negative box",
            with("box = [0.2, 3.2]", "box = [0.2, -3.2]"),
            "obstacles[0].shape.box",
            &["positive", "size[1]"],
        ),
        ("zero circle", with("circle = 0.3", "circle = 0.0"), "obstacles[3].shape.circle", &["positive"]),
        (
            "two shapes",
            with("box = [0.2, 3.2]", "box = [0.2, 3.2], circle = 1.0"),
            "obstacles[0].shape",
            &["exactly 1"],
        ),
        (
            "unknown shape",
            with("box = [0.2, 3.2]", "ellipse = [0.2, 3.2]"),
            "obstacles[0].shape.ellipse",
            &["unknown variant `ellipse`"],
        ),
        ("unknown motion", with("rotate = {", "spin = {"), "obstacles[1].motion.spin", &["unknown variant `spin`"]),
        (
            "unknown motion field",
            with("omega = 0.4", "omega = 0.4, speed = 2.0"),
            "obstacles[1].motion.rotate.speed",
            &["speed"],
        ),
        (
            "zero sine axis",
            with("axis = [0.0, 1.0]", "axis = [0.0, 0.0]"),
            "obstacles[3].motion.sine.axis",
            &["non-zero"],
        ),
        ("zero sine period", with("period = 4.0", "period = 0.0"), "obstacles[3].motion.sine.period", &["positive"]),
        ("empty world", with("max = [10.0, 6.0]", "max = [0.0, 6.0]"), "world", &["min must be below max"]),
        ("short world corner", with("min = [0.0, 0.0]", "min = [0.0]"), "world.min", &["must have 2 entries"]),
        (
            "start in collision",
            with("start = [1.0, 1.0, 0.0]", "start = [4.5, 3.0, 0.0]"),
            "start",
            &["in collision at t = 0", "obstacles[0]"],
        ),
        (
            "start hit by a moving obstacle",
            with("start = [1.0, 1.0, 0.0]", "start = [3.0, 1.0, 0.0]"),
            "start",
            &["in collision at t = 0", "obstacles[2]"],
        ),
        ("start outside", with("start = [1.0, 1.0, 0.0]", "start = [-1.0, 1.0, 0.0]"), "start", &["outside the world"]),
        (
            "goal outside the world",
            with("goal = [9.0, 5.0, 0.0]", "goal = [11.0, 5.0, 0.0]"),
            "goal",
            &["outside the world"],
        ),
        (
            "goal in a static obstacle",
            with("goal = [9.0, 5.0, 0.0]", "goal = [4.5, 2.0, 0.0]"),
            "goal",
            &["in collision", "static obstacles[0]"],
        ),
        ("zero tolerance", with("goal_tolerance = 0.3", "goal_tolerance = 0.0"), "goal_tolerance", &["positive"]),
        ("empty name", with("name = \"test/base\"", "name = \"\""), "name", &["must not be empty"]),
        ("missing name", with("name = \"test/base\"\n", ""), "", &["missing field `name`"]),
        (
            "velocity out of bounds",
            with(
                "robot = \"unicycle1\"\nstart = [1.0, 1.0, 0.0]\ngoal = [9.0, 5.0, 0.0]",
                "robot = \"unicycle2\"\nstart = [1.0, 1.0, 0.0, 0.7, 0.0]\ngoal = [9.0, 5.0, 0.0, 0.0, 0.0]",
            ),
            "start[3]",
            &["outside the model's bounds", "0.7"],
        ),
        (
            "hitch beyond the limit",
            with(
                "robot = \"unicycle1\"\nstart = [1.0, 1.0, 0.0]\ngoal = [9.0, 5.0, 0.0]",
                "robot = \"car_with_trailer\"\nstart = [1.5, 1.0, 0.0, 1.2]\ngoal = [9.0, 5.0, 0.0, 0.0]",
            ),
            "start",
            &["hitch angle"],
        ),
    ];
    assert!(cases.len() >= 15);
    for (what, text, key, reasons) in &cases {
        let result = std::panic::catch_unwind(|| Scenario::from_toml_str(text, "case.toml"));
        let e = match result {
            Ok(Ok(_)) => panic!("{what}: accepted"),
            Ok(Err(e)) => e,
            Err(_) => panic!("{what}: the loader panicked"),
        };
        assert_eq!(e.key(), *key, "{what}: {e}");
        for r in *reasons {
            assert!(e.reason().contains(r), "{what}: reason `{}` lacks `{r}`", e.reason());
        }
        assert_eq!(e.origin(), "case.toml");
        assert!(e.to_string().starts_with("case.toml"), "{what}: {e}");
        if !key.is_empty() {
            assert!(e.line_column().is_some(), "{what}: no line/column in {e}");
        }
    }
}

#[test]
fn syntax_errors_carry_line_and_column() {
    let text = with("start = [1.0, 1.0, 0.0]", "start = [1.0, 1.0, 0.0");
    let e = Scenario::from_toml_str(&text, "s.toml").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Syntax);
    let (line, _) = e.line_column().unwrap();
    assert!((4..=5).contains(&line), "{e}");
    assert!(e.to_string().starts_with("s.toml:"), "{e}");
}

#[test]
fn a_moving_obstacle_may_stand_on_the_goal() {
    // The door turns about (5, 3): the goal on the pivot is covered at t = 0.
    let text = with("goal = [9.0, 5.0, 0.0]", "goal = [5.0, 3.0, 0.0]");
    let s = Scenario::from_toml_str(&text, "park.toml").unwrap();
    assert!(!s.world().is_free(s.model(), s.goal(), 0.0));
}

#[test]
fn angles_are_not_wrapped_on_load() {
    let text = with("start = [1.0, 1.0, 0.0]", "start = [1.0, 1.0, 3.5]");
    let s = Scenario::from_toml_str(&text, "a.toml").unwrap();
    assert_eq!(s.start()[2], 3.5);
}

#[test]
fn files_that_cannot_be_read_are_io_or_syntax_errors() {
    let dir = std::env::temp_dir().join(format!("dynoflux-malformed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = Scenario::load(&dir.join("missing.toml")).unwrap_err();
    assert_eq!(missing.kind(), ErrorKind::Io);
    assert!(missing.to_string().contains("missing.toml"));
    let binary = dir.join("binary.toml");
    std::fs::write(&binary, [0x6e, 0x61, 0xff, 0xfe, 0x00]).unwrap();
    let e = Scenario::load(&binary).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Syntax);
    assert!(e.reason().contains("UTF-8"));
    std::fs::remove_dir_all(&dir).unwrap();
}

const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "[]",
    "{}",
    "[[]]",
    "\"x\"",
    "=",
    "[[obstacles]]",
    "[world]",
    "\n",
    ",",
    "]",
    "[",
    "{",
    "}",
    "true",
    "1979-05-27",
    "'''",
    "#",
    "motion = { rotate = { pivot = [1e300, 0], omega = 1e300 } }",
    "shape = { polygon = [[0,0],[1e-300,0],[0,1e-300]] }",
];

fn mutate(rng: &mut ChaCha8Rng, text: &str) -> String {
    let mut bytes = text.as_bytes().to_vec();
    let edits = 1 + index(rng, 3);
    for _ in 0..edits {
        if bytes.is_empty() {
            break;
        }
        let at = index(rng, bytes.len());
        match index(rng, 4) {
            0 => bytes[at] = b' ' + index(rng, 95) as u8,
            1 => {
                let end = (at + 1 + index(rng, 12)).min(bytes.len());
                bytes.drain(at..end);
            }
            2 => {
                let token = TOKENS[index(rng, TOKENS.len())].as_bytes();
                bytes.splice(at..at, token.iter().copied());
            }
            _ => {
                // Replace a number-looking byte run with a token.
                let end = (at + 1 + index(rng, 4)).min(bytes.len());
                let token = TOKENS[index(rng, 8)].as_bytes();
                bytes.splice(at..end, token.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

#[test]
fn random_mutations_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut accepted = 0;
    for case in 0..3000 {
        let text = mutate(&mut rng, VALID);
        let result = std::panic::catch_unwind(|| {
            if let Ok(s) = Scenario::from_toml_str(&text, "m.toml") {
                // An accepted file must also render.
                assert!(render_svg(&s, None, &[]).starts_with("<svg"));
                true
            } else {
                false
            }
        });
        match result {
            Ok(ok) => accepted += usize::from(ok),
            Err(_) => panic!("case {case} panicked on:\n{text}"),
        }
    }
    // Some mutations are harmless (inside a string, a comment): both outcomes occur.
    assert!(accepted > 0 && accepted < 3000, "accepted {accepted}");
}

#[test]
fn random_bytes_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    for case in 0..2000 {
        let len = index(&mut rng, 200);
        let bytes: Vec<u8> = (0..len)
            .map(|_| if unit(&mut rng) < 0.7 { b' ' + index(&mut rng, 95) as u8 } else { index(&mut rng, 256) as u8 })
            .collect();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let result = std::panic::catch_unwind(|| Scenario::from_toml_str(&text, "r.toml").is_ok());
        match result {
            Ok(accepted) => assert!(!accepted, "case {case}: random bytes accepted"),
            Err(_) => panic!("case {case} panicked on {bytes:?}"),
        }
    }
}
