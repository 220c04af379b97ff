//! Repository checks that run as ordinary tests, so nothing is CI-only:
//! the crate dependency direction, where polars may appear, that
//! ARCHITECTURE.md names only paths that exist, and that `.ci/run` calls the
//! README's test command.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Our crates, bottom layer first. A crate may depend only on crates of a
/// strictly lower layer (ARCHITECTURE.md, "Dependency direction").
const LAYERS: &[(&str, u32)] = &[
    ("dynoflux-dynamics", 0),
    ("dynoflux-records", 0),
    ("dynoflux-collision", 1),
    ("dynoflux-ddp", 2),
    ("dynoflux-scenario", 2),
    ("dynoflux-primitives", 3),
    ("dynoflux-planners", 4),
    ("dynoflux-bench", 5),
    ("dynoflux-report", 6),
    ("dynoflux-cli", 6),
    ("xtask", 7),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn host_triple() -> String {
    let out = Command::new("rustc").arg("-vV").output().expect("rustc -vV runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.lines().find_map(|l| l.strip_prefix("host: ")).expect("rustc -vV names the host").trim().to_owned()
}

fn metadata() -> serde_json::Value {
    // Only the host's dependencies: other platforms' crates are never
    // downloaded by a build here, and --offline must not need them.
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--offline", "--filter-platform", &host_triple()])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn layer(name: &str) -> Option<u32> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l)
}

#[test]
fn crate_dependencies_point_strictly_downward() {
    let meta = metadata();
    let members: Vec<String> =
        meta["workspace_members"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_owned()).collect();
    let mut checked = 0;
    for pkg in meta["packages"].as_array().unwrap() {
        if !members.contains(&pkg["id"].as_str().unwrap().to_owned()) {
            continue;
        }
        let name = pkg["name"].as_str().unwrap();
        let own =
            layer(name).unwrap_or_else(|| panic!("crate {name} has no layer: add it to LAYERS and ARCHITECTURE.md"));
        for dep in pkg["dependencies"].as_array().unwrap() {
            // Dev-dependencies may reach anywhere below the crate; normal and build
            // dependencies are held to the same rule, so check them all.
            let dep_name = dep["name"].as_str().unwrap();
            if let Some(l) = layer(dep_name) {
                assert!(l < own, "{name} (layer {own}) depends on {dep_name} (layer {l}): against the direction");
                checked += 1;
            }
        }
    }
    assert!(checked >= 1, "expected at least one internal dependency edge");
}

/// polars is heavy: only the report crate may pull it in, and nothing that
/// the runs or xtask link may depend on the report crate.
#[test]
fn polars_stays_in_the_report_crate() {
    let meta = metadata();
    let resolve = &meta["resolve"]["nodes"];
    let names: BTreeMap<String, String> = meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["id"].as_str().unwrap().to_owned(), p["name"].as_str().unwrap().to_owned()))
        .collect();
    let deps: BTreeMap<String, Vec<String>> = resolve
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let id = n["id"].as_str().unwrap().to_owned();
            let ds = n["deps"].as_array().unwrap().iter().map(|d| d["pkg"].as_str().unwrap().to_owned()).collect();
            (id, ds)
        })
        .collect();
    for (id, name) in &names {
        if !name.starts_with("dynoflux-") && name != "xtask" {
            continue;
        }
        // Walk the normal dependency closure.
        let mut stack = vec![id.clone()];
        let mut seen = std::collections::BTreeSet::new();
        while let Some(cur) = stack.pop() {
            if !seen.insert(cur.clone()) {
                continue;
            }
            for d in deps.get(&cur).into_iter().flatten() {
                stack.push(d.clone());
            }
        }
        let has_polars = seen.iter().any(|d| names.get(d).is_some_and(|n| n == "polars"));
        if name != "dynoflux-report" {
            assert!(!has_polars, "{name} pulls in polars; only dynoflux-report may");
        }
    }
}

#[test]
fn architecture_names_only_existing_paths() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut count = 0;
    // Paths are written in backticks and contain a slash or end in a known extension.
    for chunk in text.split('`').skip(1).step_by(2) {
        let looks_like_path = (chunk.contains('/') || chunk.ends_with(".md") || chunk.ends_with(".toml"))
            && !chunk.contains(' ')
            && !chunk.contains("://")
            && !chunk.contains('<')
            && !chunk.starts_with("../");
        if looks_like_path {
            let p = root().join(chunk.trim_end_matches('/'));
            assert!(p.exists(), "ARCHITECTURE.md names `{chunk}`, which does not exist");
            count += 1;
        }
    }
    assert!(count >= 5, "ARCHITECTURE.md should name the crates' paths");
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(text.contains(&format!("crates/{name}")), "ARCHITECTURE.md does not describe crates/{name}");
    }
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
    let line = readme
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("cargo test"))
        .expect("README.md gives a `cargo test` command on its own line");
    assert!(ci.lines().any(|l| l.trim() == line), ".ci/run does not run README's test command `{line}`");
}

/// A path written in a file: where it starts in the text and how it reads.
#[derive(Debug, PartialEq)]
struct OutsidePath {
    line: usize,
    path: String,
    why: &'static str,
}

/// Characters that can be part of a path token in source or prose.
fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '.' | '/' | '_' | '-')
}

/// The paths in `text` (the contents of the tracked file `file`, relative to
/// the repository root) that lead outside the repository: a `../` chain that
/// climbs above the root from the file's folder and from its crate's root
/// (paths in Rust code are often relative to `CARGO_MANIFEST_DIR`), an
/// absolute path into a home or work folder, or the developers' `shared/`
/// folder, which clones do not have.
fn outside_paths(file: &str, text: &str) -> Vec<OutsidePath> {
    let parts: Vec<&str> = file.split('/').collect();
    let file_depth = parts.len() - 1;
    // The crate root: crates/<name>/ or xtask/.
    let crate_depth = match parts.first() {
        Some(&"crates") if parts.len() > 2 => 2,
        Some(&"xtask") if parts.len() > 1 => 1,
        _ => file_depth,
    };
    let bases = [file_depth, crate_depth];
    let absolute: Vec<String> = ["work", "home", "root", "Users"].iter().map(|d| format!("/{d}/")).collect();
    let developers_folder = ["spec/", "reference/", "paper/", "stack.md", "style.md"];
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            if !is_path_char(chars[i]) {
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len() && is_path_char(chars[i]) {
                i += 1;
            }
            let token: String = chars[start..i].iter().collect();
            let token = token.trim_start_matches('/').to_owned();
            let rest = token.trim_start_matches("../");
            let ups = (token.len() - rest.len()) / 3;
            let mut why = None;
            if ups > 0 && bases.iter().all(|&depth| ups > depth) {
                why = Some("climbs above the repository root");
            } else if (ups > 0 && rest.starts_with("shared/") && bases.iter().all(|&depth| ups >= depth))
                || developers_folder.iter().any(|d| token.starts_with(&format!("shared/{d}")))
            {
                why = Some("names the developers' shared/ folder, which a clone does not have");
            }
            let whole: String = chars[start..i].iter().collect();
            if absolute.iter().any(|a| whole.starts_with(a.as_str())) {
                why = Some("is an absolute path on one machine");
            }
            if let Some(why) = why {
                found.push(OutsidePath { line: n + 1, path: whole, why });
            }
        }
    }
    found
}

#[test]
fn the_path_scanner_finds_paths_outside_the_repository() {
    let up3 = "../".repeat(3);
    // Spelled in two pieces so that this file does not name the folder itself.
    let bad = format!("let d = concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/{up3}{}reference/x\");", "shared/");
    assert_eq!(outside_paths("crates/a/tests/t.rs", &bad).len(), 1, "{bad}");
    let climbs = format!("see {}elsewhere/file", "../".repeat(4));
    assert_eq!(outside_paths("crates/a/tests/t.rs", &climbs).len(), 1);
    let absolute = format!("open(\"/{}/me/data.yaml\")", "home");
    assert_eq!(outside_paths("xtask/src/main.rs", &absolute).len(), 1);
    let spec = format!("the contract is {}spec/robots.md", "shared/");
    assert_eq!(outside_paths("crates/a/src/lib.rs", &spec).len(), 1);
    // Paths that stay inside: relative to the crate root or the file's folder.
    let fine = "join(\"../../tests/data/dynobench\"); include_str!(\"../profiles/quick.toml\"); a/b";
    assert_eq!(outside_paths("crates/a/tests/t.rs", fine), vec![]);
    assert_eq!(outside_paths("crates/a/src/profile.rs", "include_str!(\"../profiles/quick.toml\")"), vec![]);
}

/// A clone must be whole: no tracked file outside `docs/` may name a path
/// outside the repository (issue: the tests once read a folder beside the
/// checkout). The Dynobench copies are upstream data and are not scanned.
#[test]
fn no_tracked_file_names_a_path_outside_the_repository() {
    let out = Command::new("git").args(["ls-files", "-z"]).current_dir(root()).output().expect("git ls-files runs");
    assert!(out.status.success(), "git ls-files failed: {}", String::from_utf8_lossy(&out.stderr));
    let files: Vec<String> = out
        .stdout
        .split(|&b| b == 0)
        .filter(|s| !s.is_empty())
        .map(|s| String::from_utf8_lossy(s).into_owned())
        .collect();
    assert!(files.len() > 100, "git ls-files listed only {} files", files.len());
    let mut problems = Vec::new();
    let mut scanned = 0;
    for file in &files {
        if file.starts_with("docs/") || file.starts_with("tests/data/dynobench/") || file == "Cargo.lock" {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(root().join(file)) else { continue };
        scanned += 1;
        for p in outside_paths(file, &text) {
            problems.push(format!("{file}:{}: `{}` {}", p.line, p.path, p.why));
        }
    }
    assert!(scanned > 100, "scanned only {scanned} text files");
    assert!(problems.is_empty(), "paths outside the repository:\n{}", problems.join("\n"));
}
