//! Motions at hand-computed times (boundaries included), validation messages,
//! and the conservativeness of swept boxes.

mod common;

use std::f64::consts::PI;

use dynoflux_collision::{Aabb, After, Motion, MotionError, Obstacle, Shape};
use dynoflux_dynamics::random::{index, uniform};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn close(a: [f64; 3], b: [f64; 3]) {
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} != {b:?}");
    }
}

fn waypoints(after: After) -> Motion {
    Motion::Waypoints {
        times: vec![1.0, 3.0, 5.0],
        poses: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 1.0], [2.0, 4.0, 0.0]],
        after,
    }
}

#[test]
fn waypoints_inside_and_before() {
    for after in [After::Hold, After::Loop, After::Pingpong] {
        let m = waypoints(after);
        close(m.pose_at(-1.0), [0.0, 0.0, 0.0]);
        close(m.pose_at(0.0), [0.0, 0.0, 0.0]);
        close(m.pose_at(1.0), [0.0, 0.0, 0.0]);
        close(m.pose_at(2.0), [1.0, 0.0, 0.5]);
        close(m.pose_at(3.0), [2.0, 0.0, 1.0]);
        close(m.pose_at(4.0), [2.0, 2.0, 0.5]);
        close(m.pose_at(4.5), [2.0, 3.0, 0.25]);
    }
}

#[test]
fn waypoints_hold() {
    let m = waypoints(After::Hold);
    close(m.pose_at(5.0), [2.0, 4.0, 0.0]);
    close(m.pose_at(6.0), [2.0, 4.0, 0.0]);
    close(m.pose_at(1e6), [2.0, 4.0, 0.0]);
}

#[test]
fn waypoints_loop() {
    let m = waypoints(After::Loop);
    // Period 4; right-continuous: at 5 = 1 + 4 it is back at the first pose.
    close(m.pose_at(5.0), [0.0, 0.0, 0.0]);
    let just_before = m.pose_at(5.0 - 1e-9);
    assert!((just_before[1] - 4.0).abs() < 1e-8, "left limit is the last pose: {just_before:?}");
    close(m.pose_at(6.0), [1.0, 0.0, 0.5]);
    close(m.pose_at(7.0), [2.0, 0.0, 1.0]);
    close(m.pose_at(8.0), [2.0, 2.0, 0.5]);
    close(m.pose_at(9.0), [0.0, 0.0, 0.0]);
    close(m.pose_at(13.0), [0.0, 0.0, 0.0]);
    close(m.pose_at(403.0), [2.0, 0.0, 1.0]);
}

#[test]
fn waypoints_pingpong() {
    let m = waypoints(After::Pingpong);
    // Forward over [1, 5], backward over [5, 9], forward over [9, 13] ...
    close(m.pose_at(5.0), [2.0, 4.0, 0.0]);
    close(m.pose_at(6.0), [2.0, 2.0, 0.5]);
    close(m.pose_at(7.0), [2.0, 0.0, 1.0]);
    close(m.pose_at(8.0), [1.0, 0.0, 0.5]);
    close(m.pose_at(9.0), [0.0, 0.0, 0.0]);
    close(m.pose_at(10.0), [1.0, 0.0, 0.5]);
    close(m.pose_at(13.0), [2.0, 4.0, 0.0]);
    close(m.pose_at(14.0), [2.0, 2.0, 0.5]);
}

#[test]
fn waypoint_angles_are_not_wrapped() {
    let m =
        Motion::Waypoints { times: vec![0.0, 2.0], poses: vec![[0.0, 0.0, 0.0], [0.0, 0.0, 6.0]], after: After::Hold };
    close(m.pose_at(1.0), [0.0, 0.0, 3.0]);
}

#[test]
fn rotate_quarter_half_and_full_turn() {
    let m = Motion::Rotate { pose: [2.0, 0.0, 0.3], pivot: [1.0, 0.0], omega: PI / 2.0 };
    close(m.pose_at(0.0), [2.0, 0.0, 0.3]);
    close(m.pose_at(1.0), [1.0, 1.0, 0.3 + PI / 2.0]);
    close(m.pose_at(2.0), [0.0, 0.0, 0.3 + PI]);
    close(m.pose_at(4.0), [2.0, 0.0, 0.3 + 2.0 * PI]);
    close(m.pose_at(-1.0), [1.0, -1.0, 0.3 - PI / 2.0]);
    // Turning about its own centre: the position never changes.
    let door = Motion::Rotate { pose: [5.0, 3.0, 0.0], pivot: [5.0, 3.0], omega: 0.4 };
    close(door.pose_at(7.0), [5.0, 3.0, 2.8]);
}

#[test]
fn linear_forward_and_backward_in_time() {
    let m = Motion::Linear { pose: [1.0, 2.0, 0.5], velocity: [0.5, -1.0], omega: 0.25 };
    close(m.pose_at(2.0), [2.0, 0.0, 1.0]);
    close(m.pose_at(-2.0), [0.0, 4.0, 0.0]);
}

#[test]
fn sine_quarter_periods() {
    let m = Motion::Sine { pose: [1.0, 1.0, 0.7], axis: [3.0, 4.0], amplitude: 2.0, period: 4.0, phase: 0.0 };
    close(m.pose_at(0.0), [1.0, 1.0, 0.7]);
    close(m.pose_at(1.0), [2.2, 2.6, 0.7]);
    close(m.pose_at(2.0), [1.0, 1.0, 0.7]);
    close(m.pose_at(3.0), [-0.2, -0.6, 0.7]);
    close(m.pose_at(4.0), [1.0, 1.0, 0.7]);
    let shifted =
        Motion::Sine { pose: [1.0, 1.0, 0.7], axis: [3.0, 4.0], amplitude: 2.0, period: 4.0, phase: PI / 2.0 };
    close(shifted.pose_at(0.0), [2.2, 2.6, 0.7]);
}

#[test]
fn static_and_degenerate_motions() {
    let pose = [1.0, 2.0, 3.0];
    assert!(Motion::Static { pose }.is_static());
    close(Motion::Static { pose }.pose_at(123.0), pose);
    assert!(Motion::Rotate { pose, pivot: [0.0, 0.0], omega: 0.0 }.is_static());
    assert!(!Motion::Rotate { pose, pivot: [0.0, 0.0], omega: 0.1 }.is_static());
    assert!(Motion::Linear { pose, velocity: [0.0, 0.0], omega: 0.0 }.is_static());
    assert!(!Motion::Linear { pose, velocity: [0.0, 0.0], omega: 0.1 }.is_static());
    assert!(Motion::Sine { pose, axis: [1.0, 0.0], amplitude: 0.0, period: 1.0, phase: 0.0 }.is_static());
    assert!(Motion::Waypoints { times: vec![0.0, 1.0], poses: vec![pose, pose], after: After::Loop }.is_static());
    assert!(!waypoints(After::Hold).is_static());
}

fn err(m: Motion) -> String {
    m.validate().unwrap_err().to_string()
}

#[test]
fn validation_messages_name_the_key() {
    let pose = [0.0; 3];
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0, 4.0, 3.0], poses: vec![pose; 3], after: After::Hold }),
        "times must be strictly increasing: times[2] = 3 <= times[1] = 4"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0, 0.0], poses: vec![pose; 2], after: After::Hold }),
        "times must be strictly increasing: times[1] = 0 <= times[0] = 0"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0], poses: vec![pose], after: After::Hold }),
        "times must have at least 2 entries, got 1"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0, 1.0, 2.0], poses: vec![pose; 2], after: After::Hold }),
        "poses must have as many entries as times: 3 times, 2 poses"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![-1.0, 1.0], poses: vec![pose; 2], after: After::Hold }),
        "times must start at >= 0: times[0] = -1"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0, 1.0], poses: vec![pose, [0.0, f64::NAN, 0.0]], after: After::Hold }),
        "poses must be finite: poses[1][1] = NaN"
    );
    assert_eq!(
        err(Motion::Waypoints { times: vec![0.0, f64::INFINITY], poses: vec![pose; 2], after: After::Hold }),
        "times must be finite: times[1] = inf"
    );
    assert_eq!(err(Motion::Static { pose: [0.0, 0.0, f64::NAN] }), "pose must be finite: pose[2] = NaN");
    assert_eq!(
        err(Motion::Rotate { pose, pivot: [f64::NAN, 0.0], omega: 1.0 }),
        "pivot must be finite: pivot[0] = NaN"
    );
    assert_eq!(err(Motion::Rotate { pose, pivot: [0.0, 0.0], omega: f64::NAN }), "omega must be finite: omega = NaN");
    assert_eq!(
        err(Motion::Linear { pose, velocity: [0.0, f64::INFINITY], omega: 0.0 }),
        "velocity must be finite: velocity[1] = inf"
    );
    let sine =
        |axis: [f64; 2], amplitude: f64, period: f64, phase: f64| Motion::Sine { pose, axis, amplitude, period, phase };
    assert_eq!(err(sine([0.0, 0.0], 1.0, 1.0, 0.0)), "axis must be non-zero: axis = [0, 0]");
    assert_eq!(err(sine([1.0, 0.0], 1.0, 0.0, 0.0)), "period must be positive: period = 0");
    assert_eq!(err(sine([1.0, 0.0], 1.0, -2.0, 0.0)), "period must be positive: period = -2");
    assert_eq!(err(sine([1.0, 0.0], f64::NAN, 1.0, 0.0)), "amplitude must be finite: amplitude = NaN");
    assert_eq!(err(sine([1.0, 0.0], 1.0, 1.0, f64::NAN)), "phase must be finite: phase = NaN");
    assert!(sine([1.0, 0.0], -1.0, 1.0, 0.5).validate().is_ok());
}

#[test]
fn obstacle_new_validates_shape_and_motion() {
    let pose = [0.0; 3];
    let bad_shape = Obstacle::new(Shape::Circle { radius: -1.0 }, Motion::Static { pose });
    assert!(matches!(bad_shape, Err(MotionError::Shape(_))));
    assert_eq!(bad_shape.unwrap_err().to_string(), "radius must be positive and finite: radius = -1");
    let bad_motion = Obstacle::new(Shape::circle(1.0).unwrap(), Motion::Static { pose: [f64::NAN, 0.0, 0.0] });
    assert!(matches!(bad_motion, Err(MotionError::NotFinite { field: "pose", .. })));
}

fn contains(outer: &Aabb, inner: &Aabb) -> bool {
    outer.min[0] <= inner.min[0]
        && outer.min[1] <= inner.min[1]
        && outer.max[0] >= inner.max[0]
        && outer.max[1] >= inner.max[1]
}

/// Sampled times inside `[t0, t1]`: both ends, a dense grid, random times,
/// and the times right before and at every waypoint boundary the motion
/// could reach (shifted by whole periods).
fn sample_times(rng: &mut ChaCha8Rng, m: &Motion, t0: f64, t1: f64) -> Vec<f64> {
    let mut ts = vec![t0, t1];
    ts.extend((0..=200).map(|i| t0 + (t1 - t0) * i as f64 / 200.0));
    ts.extend((0..100).map(|_| uniform(rng, t0, t1)));
    if let Motion::Waypoints { times, .. } = m {
        let span = times[times.len() - 1] - times[0];
        for k in 0..40 {
            for &ti in times {
                for t in [ti + k as f64 * span, ti + k as f64 * span - 1e-9] {
                    if t >= t0 && t <= t1 {
                        ts.push(t);
                    }
                }
            }
        }
    }
    ts
}

#[test]
fn swept_boxes_contain_every_sampled_pose() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for case in 0..1500 {
        let kind = case % 5;
        let o = common::random_obstacle(&mut rng, kind, [-3.0, -3.0], [3.0, 3.0]);
        let t0 = uniform(&mut rng, -3.0, 20.0);
        let len = match index(&mut rng, 3) {
            0 => uniform(&mut rng, 0.0, 0.3),
            1 => uniform(&mut rng, 0.0, 3.0),
            _ => uniform(&mut rng, 0.0, 40.0),
        };
        let t1 = t0 + len;
        let swept = o.swept_aabb(t0, t1);
        assert_eq!(swept, o.swept_aabb(t1, t0));
        let all = o.all_time_aabb();
        for t in sample_times(&mut rng, o.motion(), t0, t1) {
            let at = o.aabb_at_pose(o.pose_at(t));
            assert!(contains(&swept, &at), "case {case} ({:?}) at t = {t}: {at:?} outside {swept:?}", o.motion());
            assert!(contains(&all, &at), "case {case}: all-time box misses t = {t}");
        }
    }
}

#[test]
fn swept_boxes_are_tight_where_exact() {
    // A static box's sweep is its own box (plus the rounding pad).
    let o = Obstacle::new(Shape::new_box([2.0, 1.0]).unwrap(), Motion::Static { pose: [1.0, 1.0, 0.0] }).unwrap();
    let b = o.swept_aabb(0.0, 100.0);
    assert!((b.min[0] - 0.0).abs() < 1e-8 && (b.max[0] - 2.0).abs() < 1e-8 && (b.min[1] - 0.5).abs() < 1e-8);
    // A sliding box (constant angle) sweeps exactly between its end boxes.
    let slide = Obstacle::new(
        Shape::new_box([2.0, 1.0]).unwrap(),
        Motion::Linear { pose: [0.0, 0.0, 0.0], velocity: [1.0, 0.0], omega: 0.0 },
    )
    .unwrap();
    let b = slide.swept_aabb(0.0, 3.0);
    assert!((b.min[0] + 1.0).abs() < 1e-8 && (b.max[0] - 4.0).abs() < 1e-8 && (b.max[1] - 0.5).abs() < 1e-8);
    assert_eq!(slide.all_time_aabb(), Aabb::EVERYTHING);
}
