//! The suite's instances show what their paper rows are about, as data the
//! code checks:
//! - every witness arrives no earlier than the certified arrival-time bound;
//! - every dynamic instance states an `earliest_arrival` claim, and the bound
//!   certifies it;
//! - every dynamic instance's moving obstacles matter: its static witness
//!   (the best known trajectory without them) passes the checker without the
//!   moving obstacles and fails it with them, and the bound or the best known
//!   cost rises above the static one;
//! - every best known cost lies in [0.8, 1.25] x the paper's best c.

use std::path::{Path, PathBuf};

use dynoflux_scenario::bound::{BoundOptions, arrival_lower_bound};
use dynoflux_scenario::{Scenario, Trajectory, check};

/// Band of the best known cost relative to the paper's best c.
const BAND: (f64, f64) = (0.8, 1.25);

fn suite() -> Vec<(PathBuf, Scenario)> {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let mut files = Vec::new();
    for robot in std::fs::read_dir(&root).unwrap() {
        for f in std::fs::read_dir(robot.unwrap().path()).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    files.into_iter().map(|p| (p.clone(), Scenario::load(&p).unwrap_or_else(|e| panic!("{e}")))).collect()
}

fn is_dynamic(s: &Scenario) -> bool {
    s.world().obstacles().iter().any(|o| !o.is_static())
}

fn load(path: &Path) -> Trajectory {
    Trajectory::load(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_suite_has_25_instances_and_21_are_dynamic() {
    let all = suite();
    assert_eq!(all.len(), 25);
    assert_eq!(all.iter().filter(|(_, s)| is_dynamic(s)).count(), 21);
}

#[test]
fn every_witness_arrives_after_the_certified_bound_and_every_claim_is_certified() {
    for (path, s) in suite() {
        let b = arrival_lower_bound(&s, &BoundOptions::default());
        let w = s.witness_path().unwrap_or_else(|| panic!("{}: no witness", path.display()));
        let traj = load(w);
        assert!(check(&s, &traj).is_valid(), "{}: the witness fails the checker", path.display());
        assert!(
            b.t_lb <= traj.cost + 1e-9,
            "{}: bound {} s above the witness's {} s",
            path.display(),
            b.t_lb,
            traj.cost
        );
        match s.earliest_arrival() {
            Some(claim) => assert!(
                b.t_lb + 1e-9 >= claim,
                "{}: earliest_arrival {claim} s is not certified (bound {} s)",
                path.display(),
                b.t_lb
            ),
            None => assert!(!is_dynamic(&s), "{}: a dynamic instance must state earliest_arrival", path.display()),
        }
    }
}

#[test]
fn the_moving_obstacles_of_every_dynamic_instance_matter() {
    for (path, s) in suite().into_iter().filter(|(_, s)| is_dynamic(s)) {
        let what = path.display();
        let sw = s.static_witness_path().unwrap_or_else(|| panic!("{what}: no static witness"));
        let static_traj = load(sw);
        let without = s.without_moving_obstacles();
        assert!(
            check(&without, &static_traj).is_valid(),
            "{what}: the static witness fails without the moving obstacles"
        );
        assert!(!check(&s, &static_traj).is_valid(), "{what}: the static witness passes with the moving obstacles");
        let witness = load(s.witness_path().unwrap());
        let b = arrival_lower_bound(&s, &BoundOptions::default());
        let st = arrival_lower_bound(&s, &BoundOptions { static_only: true, ..BoundOptions::default() });
        assert!(
            b.t_lb > st.t_lb + 1e-9 || witness.cost > static_traj.cost + 1e-9,
            "{what}: neither the bound ({} s against {} s) nor the best cost ({} s against {} s) rises",
            b.t_lb,
            st.t_lb,
            witness.cost,
            static_traj.cost
        );
    }
}

#[test]
fn every_best_known_cost_is_within_the_band_of_the_papers_best_c() {
    for (path, s) in suite() {
        let paper = s.paper_cost().unwrap_or_else(|| panic!("{}: no paper_cost", path.display()));
        let cost = load(s.witness_path().unwrap()).cost;
        let ratio = cost / paper;
        assert!(
            (BAND.0..=BAND.1).contains(&ratio),
            "{}: best known cost {cost} s is {ratio:.2} x the paper's {paper} s",
            path.display()
        );
    }
}
