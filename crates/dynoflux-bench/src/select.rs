//! Selecting scenario files: globs and names relative to the repository root.
//!
//! A pattern is a `/`-separated path whose segments may hold `*` (any run of
//! characters but `/`) and `?` (one character); a segment `**` matches any
//! number of folders. A pattern without the `.toml` extension is a scenario
//! name, wildcards allowed: `unicycle1/wait` means
//! `scenarios/unicycle1/wait.toml`, `unicycle1/*` every unicycle1 instance
//! and `*/wait` both wait rooms. Matches are sorted; hidden files and
//! folders (leading `.`) are skipped by wildcards.

use std::path::Path;

use crate::error::BenchError;

/// The files (paths relative to `root`, `/`-separated, sorted, unique)
/// matched by `patterns`. Every pattern must match at least one file; the
/// error names the pattern by its index in `key` (`scenarios[2]`).
pub fn select_files(root: &Path, patterns: &[String], origin: &str, key: &str) -> Result<Vec<String>, BenchError> {
    let mut out: Vec<String> = Vec::new();
    for (i, pattern) in patterns.iter().enumerate() {
        let pattern = normalize_pattern(pattern);
        let mut found = Vec::new();
        let segments: Vec<&str> = pattern.split('/').filter(|s| !s.is_empty() && *s != ".").collect();
        walk(root, "", &segments, &mut found);
        if found.is_empty() {
            return Err(BenchError::config(
                origin,
                format!("{key}[{i}]"),
                format!("`{pattern}` matches no file under {}", root.display()),
            ));
        }
        found.sort();
        for f in found {
            if !out.contains(&f) {
                out.push(f);
            }
        }
    }
    Ok(out)
}

/// `unicycle1/wait` -> `scenarios/unicycle1/wait.toml`, `unicycle1/*` ->
/// `scenarios/unicycle1/*.toml`; a path with a `.toml` ending stays as it is.
fn normalize_pattern(p: &str) -> String {
    let p = p.trim().trim_start_matches("./");
    if p.ends_with(".toml") { p.to_owned() } else { format!("scenarios/{p}.toml") }
}

fn walk(dir: &Path, rel: &str, segments: &[&str], out: &mut Vec<String>) {
    let Some((first, rest)) = segments.split_first() else {
        return;
    };
    let join = |name: &str| if rel.is_empty() { name.to_owned() } else { format!("{rel}/{name}") };
    if *first == "**" {
        // Zero folders, or one more folder and `**` again.
        walk(dir, rel, rest, out);
        for (name, is_dir) in entries(dir) {
            if is_dir && !name.starts_with('.') {
                walk(&dir.join(&name), &join(&name), segments, out);
            }
        }
        return;
    }
    if !first.contains(['*', '?']) {
        let path = dir.join(first);
        if rest.is_empty() {
            if path.is_file() {
                out.push(join(first));
            }
        } else if path.is_dir() {
            walk(&path, &join(first), rest, out);
        }
        return;
    }
    for (name, is_dir) in entries(dir) {
        if name.starts_with('.') || !wildcard_match(first, &name) {
            continue;
        }
        if rest.is_empty() {
            if !is_dir {
                out.push(join(&name));
            }
        } else if is_dir {
            walk(&dir.join(&name), &join(&name), rest, out);
        }
    }
}

fn entries(dir: &Path) -> Vec<(String, bool)> {
    let Ok(read) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    read.filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let is_dir = e.path().is_dir();
            Some((name, is_dir))
        })
        .collect()
}

/// Whether `name` matches the one-segment pattern (`*`, `?`).
pub fn wildcard_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // Greedy matching with backtracking to the last `*`.
    let (mut i, mut j) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if let Some((si, sj)) = star {
            i = si + 1;
            j = sj + 1;
            star = Some((si, sj + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_match_within_a_segment() {
        assert!(wildcard_match("*.toml", "wait.toml"));
        assert!(!wildcard_match("*.toml", "wait.witness.json"));
        assert!(wildcard_match("w?it*", "wait.toml"));
        assert!(wildcard_match("*a*b*", "xxaxxbxx"));
        assert!(!wildcard_match("*a*b", "xxaxxbxx"));
        assert!(wildcard_match("*", ""));
    }

    #[test]
    fn globs_and_names_select_sorted_files() {
        let root = std::env::temp_dir().join(format!("dynoflux-select-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for f in ["scenarios/u1/a.toml", "scenarios/u1/b.toml", "scenarios/u2/a.toml", "scenarios/u2/a.witness.json"] {
            std::fs::create_dir_all(root.join(f).parent().unwrap()).unwrap();
            std::fs::write(root.join(f), "").unwrap();
        }
        let pats = vec!["scenarios/*/a.toml".to_owned(), "u1/b".to_owned(), "scenarios/u1/a.toml".to_owned()];
        let got = select_files(&root, &pats, "p.toml", "scenarios").unwrap();
        assert_eq!(got, vec!["scenarios/u1/a.toml", "scenarios/u2/a.toml", "scenarios/u1/b.toml"]);
        let all = select_files(&root, &["scenarios/**/*.toml".to_owned()], "p.toml", "scenarios").unwrap();
        assert_eq!(all.len(), 3);
        // Names take wildcards too, and match scenario files only (not witnesses).
        let u2 = select_files(&root, &["u2/*".to_owned(), "*/b".to_owned()], "p.toml", "scenarios").unwrap();
        assert_eq!(u2, vec!["scenarios/u2/a.toml", "scenarios/u1/b.toml"]);
        let e = select_files(&root, &["nope/*".to_owned()], "p.toml", "scenarios").unwrap_err();
        assert!(e.to_string().starts_with("p.toml: scenarios[0]: `scenarios/nope/*.toml` matches no file"), "{e}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
