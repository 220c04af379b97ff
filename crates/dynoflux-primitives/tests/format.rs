//! The file format: determinism, round trips and rejection of bad files.

use std::path::{Path, PathBuf};

use dynoflux_dynamics::RobotKind;
use dynoflux_primitives::file::{MAGIC, fnv1a64};
use dynoflux_primitives::generator::generate_random_set;
use dynoflux_primitives::{Origin, Primitive, PrimitiveError, PrimitiveSet, RandomParams};

fn small_set(robot: RobotKind, seed: u64, count: usize) -> PrimitiveSet {
    let model = robot.model();
    generate_random_set(model.as_ref(), &RandomParams::for_robot(robot), seed, count).unwrap()
}

fn temp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("dfp-test-{}-{name}", std::process::id()))
}

#[test]
fn same_seed_and_parameters_give_a_byte_identical_file() {
    for robot in RobotKind::ALL {
        let a = temp_path(&format!("{robot}-a.dfp"));
        let b = temp_path(&format!("{robot}-b.dfp"));
        small_set(robot, 99, 40).save_atomic(&a).unwrap();
        small_set(robot, 99, 40).save_atomic(&b).unwrap();
        let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(ba, bb, "{robot}");
        let other = small_set(robot, 100, 40).to_bytes();
        assert_ne!(ba, other, "{robot}: a different seed must change the file");
        let _ = std::fs::remove_file(&a);
        let _ = std::fs::remove_file(&b);
    }
}

#[test]
fn save_and_load_round_trip_exactly() {
    for robot in RobotKind::ALL {
        let set = small_set(robot, 5, 30);
        let path = temp_path(&format!("{robot}-rt.dfp"));
        set.save_atomic(&path).unwrap();
        let model = robot.model();
        let back = PrimitiveSet::load_for(&path, model.as_ref()).unwrap();
        assert_eq!(back, set, "{robot}");
        assert_eq!(back.header.count, 30);
        assert_eq!(back.header.model_id, robot.dynobench_id());
        let _ = std::fs::remove_file(&path);
        // No temporary file is left behind.
        let dir = std::fs::read_dir(std::env::temp_dir()).unwrap();
        let tmp_left = dir.flatten().any(|e| e.file_name().to_string_lossy().contains(&format!("{robot}-rt.dfp.tmp")));
        assert!(!tmp_left);
    }
}

#[test]
fn truncated_file_is_an_error_at_every_length() {
    let bytes = small_set(RobotKind::Unicycle2, 3, 6).to_bytes();
    let p = Path::new("cut.dfp");
    for cut in 0..bytes.len() {
        let err = PrimitiveSet::from_bytes(&bytes[..cut], p).expect_err("truncated file accepted");
        match err {
            PrimitiveError::Truncated { .. } | PrimitiveError::NotAPrimitiveFile { .. } => {}
            other => panic!("cut at {cut}: unexpected error {other}"),
        }
    }
    // A real truncated file on disk.
    let path = temp_path("truncated.dfp");
    std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
    let err = PrimitiveSet::load(&path).unwrap_err();
    assert!(matches!(err, PrimitiveError::Truncated { what: "body", .. }), "{err}");
    assert!(err.to_string().contains("truncated.dfp"), "error must name the file: {err}");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn every_flipped_byte_is_detected() {
    let bytes = small_set(RobotKind::CarWithTrailer, 8, 4).to_bytes();
    let p = Path::new("flip.dfp");
    for i in 0..bytes.len() {
        for mask in [0x01u8, 0x80, 0xff] {
            let mut b = bytes.clone();
            b[i] ^= mask;
            assert!(PrimitiveSet::from_bytes(&b, p).is_err(), "flip {mask:#x} at byte {i} accepted");
        }
    }
    // One appended byte too.
    let mut b = bytes.clone();
    b.push(0);
    assert!(matches!(PrimitiveSet::from_bytes(&b, p), Err(PrimitiveError::InvalidContent { .. })));
}

#[test]
fn a_flipped_data_byte_reports_a_content_checksum_mismatch() {
    let bytes = small_set(RobotKind::Unicycle1, 8, 4).to_bytes();
    let mut b = bytes.clone();
    let last = b.len() - 5;
    b[last] ^= 0x10;
    let err = PrimitiveSet::from_bytes(&b, Path::new("x.dfp")).unwrap_err();
    assert!(matches!(err, PrimitiveError::ChecksumMismatch { what: "content", .. }), "{err}");
}

#[test]
fn wrong_model_is_rejected() {
    let set = small_set(RobotKind::Unicycle1, 1, 5);
    let path = temp_path("wrong-model.dfp");
    set.save_atomic(&path).unwrap();
    let other = RobotKind::CarWithTrailer.model();
    let err = PrimitiveSet::load_for(&path, other.as_ref()).unwrap_err();
    match &err {
        PrimitiveError::WrongModel { expected, found, .. } => {
            assert_eq!(expected, "car1_v0");
            assert_eq!(found, "unicycle1_v0");
        }
        e => panic!("unexpected {e}"),
    }
    let _ = std::fs::remove_file(&path);
}

/// Re-encodes a file with a modified JSON header and a valid header checksum.
fn with_header(bytes: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    let hlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[16..16 + hlen]).unwrap();
    edit(&mut header);
    let json = serde_json::to_vec(&header).unwrap();
    let mut out = Vec::new();
    out.extend_from_slice(&bytes[..12]);
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out.extend_from_slice(&bytes[16 + hlen + 8..]);
    out
}

#[test]
fn consistent_but_wrong_headers_are_rejected() {
    let bytes = small_set(RobotKind::PlanarRotor, 2, 3).to_bytes();
    let p = Path::new("h.dfp");
    // Untouched re-encoding is accepted (the helper itself is right).
    assert!(PrimitiveSet::from_bytes(&with_header(&bytes, |_| {}), p).is_ok());
    let unknown = with_header(&bytes, |h| h["model_id"] = "quad3d_v0".into());
    assert!(matches!(PrimitiveSet::from_bytes(&unknown, p), Err(PrimitiveError::UnknownModel { .. })));
    // A header claiming another model: its dimensions do not match.
    let other = with_header(&bytes, |h| {
        h["model_id"] = "unicycle1_v0".into();
        h["robot"] = "unicycle1".into();
    });
    assert!(matches!(PrimitiveSet::from_bytes(&other, p), Err(PrimitiveError::InvalidContent { .. })));
    let count = with_header(&bytes, |h| h["count"] = 4.into());
    assert!(PrimitiveSet::from_bytes(&count, p).is_err());
    let garbage = with_header(&bytes, |h| *h = serde_json::json!({"hello": 1}));
    assert!(matches!(PrimitiveSet::from_bytes(&garbage, p), Err(PrimitiveError::Header { .. })));
}

#[test]
fn wrong_version_and_magic_are_rejected() {
    let bytes = small_set(RobotKind::Unicycle1, 2, 3).to_bytes();
    let p = Path::new("v.dfp");
    let mut v2 = bytes.clone();
    v2[8..12].copy_from_slice(&2u32.to_le_bytes());
    match PrimitiveSet::from_bytes(&v2, p) {
        Err(PrimitiveError::UnsupportedVersion { found: 2, supported: 1, .. }) => {}
        other => panic!("unexpected {other:?}"),
    }
    let mut magic = bytes.clone();
    magic[0] = b'X';
    assert!(matches!(PrimitiveSet::from_bytes(&magic, p), Err(PrimitiveError::NotAPrimitiveFile { .. })));
    assert!(matches!(
        PrimitiveSet::from_bytes(b"hello world, not a file", p),
        Err(PrimitiveError::NotAPrimitiveFile { .. })
    ));
    assert_eq!(&bytes[..8], &MAGIC);
    let missing = PrimitiveSet::load(Path::new("/nonexistent/dir/x.dfp")).unwrap_err();
    assert!(matches!(missing, PrimitiveError::Io { .. }));
}

#[test]
fn non_finite_values_are_rejected_even_with_valid_checksums() {
    let model = RobotKind::Unicycle1.model();
    let good = small_set(RobotKind::Unicycle1, 2, 2);
    let mut states = good.primitives[0].states().to_vec();
    states[4] = f64::NAN;
    let bad = Primitive::new(3, 2, states, good.primitives[0].controls().to_vec()).unwrap();
    let set = PrimitiveSet::assemble(
        model.as_ref(),
        good.header.generator.clone(),
        2,
        vec![(Origin { draw: 0, piece: 0 }, bad)],
    )
    .unwrap();
    let err = PrimitiveSet::from_bytes(&set.to_bytes(), Path::new("nan.dfp")).unwrap_err();
    assert!(matches!(err, PrimitiveError::InvalidContent { .. }), "{err}");
}

#[test]
fn header_is_self_describing_json() {
    let bytes = small_set(RobotKind::Unicycle2, 11, 7).to_bytes();
    let hlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let h: serde_json::Value = serde_json::from_slice(&bytes[16..16 + hlen]).unwrap();
    assert_eq!(h["format_version"], 1);
    assert_eq!(h["model_id"], "unicycle2_v0");
    assert_eq!(h["generator"]["kind"], "random");
    assert_eq!(h["generator"]["params"]["min_steps"], 5);
    assert_eq!(h["seed"], 11);
    assert_eq!(h["count"], 7);
    assert!(h["content_hash"].as_str().unwrap().starts_with("fnv1a64w:"));
}
