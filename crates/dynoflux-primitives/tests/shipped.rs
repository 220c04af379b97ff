//! The shipped sets under `primitives/`: valid, and not stale.

use std::path::{Path, PathBuf};

use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::generator::{Generator, generate_random_set, time_optimal_draw};
use dynoflux_primitives::{
    GeneratorKind, PrimitiveSet, RandomParams, TimeOptimalParams, default_count, default_seed, set_path,
};

const KINDS: [GeneratorKind; 2] = [GeneratorKind::Random, GeneratorKind::TimeOptimal];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../primitives")
}

fn shipped(robot: RobotKind, kind: GeneratorKind) -> (PathBuf, PrimitiveSet) {
    let path = set_path(&root(), robot, kind, default_count(robot));
    let model = robot.model();
    let set = PrimitiveSet::load_for(&path, model.as_ref())
        .unwrap_or_else(|e| panic!("{e} (regenerate with `cargo xtask gen-primitives`)"));
    (path, set)
}

#[test]
fn shipped_sets_replay_exactly_start_canonical_and_respect_bounds() {
    for robot in RobotKind::ALL {
        for kind in KINDS {
            let (path, set) = shipped(robot, kind);
            let model = robot.model();
            assert_eq!(set.len(), default_count(robot), "{}", path.display());
            assert_eq!(set.header.seed, default_seed(robot, kind), "{}", path.display());
            assert_eq!(set.header.generator.kind(), kind);
            set.validate(model.as_ref(), 1e-12).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}

#[test]
fn shipped_random_sets_regenerate_byte_identically() {
    for robot in RobotKind::ALL {
        let (path, set) = shipped(robot, GeneratorKind::Random);
        let Generator::Random(params) = &set.header.generator else { panic!("{}: not random", path.display()) };
        // The recorded parameters are the current defaults (no silent drift).
        assert_eq!(params, &RandomParams::for_robot(robot), "{}", path.display());
        let model = robot.model();
        let again = generate_random_set(model.as_ref(), params, set.header.seed, set.len()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(again.to_bytes() == bytes, "{} is stale: regenerate with `cargo xtask gen-primitives`", path.display());
    }
}

/// Regenerating a whole time-optimal set takes minutes, so this regenerates
/// the draws behind the first primitives of each file and compares them bit
/// for bit.
#[test]
fn shipped_time_optimal_sets_regenerate_their_first_draws() {
    for robot in RobotKind::ALL {
        let (path, set) = shipped(robot, GeneratorKind::TimeOptimal);
        let Generator::TimeOptimal(params) = &set.header.generator else {
            panic!("{}: not time-optimal", path.display())
        };
        assert_eq!(params, &TimeOptimalParams::for_robot(robot), "{}", path.display());
        let model = robot.model();
        for (p, origin) in set.primitives.iter().zip(&set.origins).take(3) {
            let draw = time_optimal_draw(model.as_ref(), params, set.header.seed, origin.draw).unwrap();
            let again = draw.pieces.get(origin.piece as usize);
            assert!(again == Some(p), "{}: draw {origin:?} is stale: regenerate", path.display());
        }
    }
}

/// The full check (minutes in debug): every shipped time-optimal set equals a
/// fresh sequential generation byte for byte. Run with `--ignored`.
#[test]
#[ignore = "regenerates every time-optimal set (minutes)"]
fn shipped_time_optimal_sets_regenerate_byte_identically() {
    for robot in RobotKind::ALL {
        let (path, set) = shipped(robot, GeneratorKind::TimeOptimal);
        let Generator::TimeOptimal(params) = &set.header.generator else {
            panic!("{}: not time-optimal", path.display())
        };
        let model = robot.model();
        let again = dynoflux_primitives::generator::generate_time_optimal_set(
            model.as_ref(),
            params,
            set.header.seed,
            set.len(),
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(again.to_bytes() == bytes, "{} is stale: regenerate with `cargo xtask gen-primitives`", path.display());
    }
}
