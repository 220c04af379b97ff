//! The shipped profiles and sweeps resolve against this repository: every
//! scenario they name exists and loads, every planner and parameter exists,
//! every primitive file is there; and the quick profile stays within its
//! budget (under 8 minutes of worst-case compute on 2 cores).

use std::path::{Path, PathBuf};

use dynoflux_bench::{ExperimentFile, ResolveOptions, resolve};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn shipped_profiles_resolve_and_quick_fits_its_budget() {
    let root = root();
    let opts = ResolveOptions { root: &root, test_planners: false };
    let (quick, origin) = ExperimentFile::load("quick").unwrap();
    let q = resolve(&quick, &origin, opts).unwrap();
    let robots: std::collections::BTreeSet<_> = q.scenarios.iter().map(|s| s.robot).collect();
    assert_eq!(robots.len(), 4, "the quick profile covers the four robots");
    assert_eq!(q.configs.len(), dynoflux_planners::planner_names().len(), "all planners of the registry");
    let worst_case_s = q.len() as f64 * q.time_limit / 2.0;
    assert!(worst_case_s < 8.0 * 60.0, "quick: {} runs x {} s / 2 cores = {worst_case_s} s", q.len(), q.time_limit);

    let (paper, origin) = ExperimentFile::load("paper").unwrap();
    let p = resolve(&paper, &origin, opts).unwrap();
    assert_eq!((p.scenarios.len(), p.seeds.len(), p.time_limit), (25, 20, 180.0));
    assert!(p.seeds.iter().all(|&s| s >= 1000), "the paper profile runs on exam seeds: {:?}", p.seeds);

    let fidelity = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/fidelity.toml");
    let origin = fidelity.display().to_string();
    let (file, _) = ExperimentFile::load(&origin).unwrap();
    let f = resolve(&file, &origin, opts).unwrap();
    assert_eq!((f.scenarios.len(), f.seeds.len(), f.time_limit, f.stop_at_first_solution), (4, 20, 60.0, true));
    assert!(f.seeds.iter().all(|&s| s >= 1000), "the fidelity profile runs on exam seeds: {:?}", f.seeds);
    assert_eq!(p.configs.len(), dynoflux_planners::planner_names().len(), "the paper profile runs every planner");
}

#[test]
fn shipped_sweeps_resolve() {
    let root = root();
    let opts = ResolveOptions { root: &root, test_planners: false };
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps")).unwrap() {
        let path = entry.unwrap().path();
        let origin = path.display().to_string();
        let (file, _) = ExperimentFile::load(&origin).unwrap();
        let e = resolve(&file, &origin, opts).unwrap_or_else(|e| panic!("{e}"));
        assert!(e.sweep && e.configs.iter().all(|c| !c.tags.is_empty()), "{origin}");
    }
}
