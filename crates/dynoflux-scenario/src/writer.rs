//! The canonical TOML layout of a `ScenarioSpec` (used by the Dynobench import).
//!
//! Written by hand rather than with `toml::to_string` so that obstacles come
//! out as in the documented examples: one `[[obstacles]]` table each, with
//! `shape` and `motion` as inline tables.

use std::fmt::Write as _;

use crate::spec::{AfterSpec, MotionSpec, ObstacleSpec, ScenarioSpec, ShapeSpec};

/// The TOML text of `spec`.
pub(crate) fn write_spec(spec: &ScenarioSpec) -> String {
    let mut out = String::new();
    line(&mut out, "name", &string(&spec.name));
    line(&mut out, "description", &string(&spec.description));
    line(&mut out, "robot", &string(&spec.robot));
    line(&mut out, "start", &floats(&spec.start));
    line(&mut out, "goal", &floats(&spec.goal));
    if let Some(tol) = spec.goal_tolerance {
        line(&mut out, "goal_tolerance", &float(tol));
    }
    if let Some(cost) = spec.paper_cost {
        line(&mut out, "paper_cost", &float(cost));
    }
    if let Some(timing) = &spec.timing {
        line(&mut out, "timing", &string(timing));
    }
    if let Some(notes) = &spec.notes {
        line(&mut out, "notes", &string(notes));
    }
    if let Some(t) = spec.earliest_arrival {
        line(&mut out, "earliest_arrival", &float(t));
    }
    if let Some(witness) = &spec.witness {
        line(&mut out, "witness", &string(witness));
    }
    if let Some(witness) = &spec.static_witness {
        line(&mut out, "static_witness", &string(witness));
    }
    out.push_str("\n[world]\n");
    line(&mut out, "min", &floats(&spec.world.min));
    line(&mut out, "max", &floats(&spec.world.max));
    for obstacle in &spec.obstacles {
        out.push_str("\n[[obstacles]]\n");
        write_obstacle(&mut out, obstacle);
    }
    out
}

fn write_obstacle(out: &mut String, obstacle: &ObstacleSpec) {
    let shape = match &obstacle.shape {
        ShapeSpec::Box(size) => format!("{{ box = {} }}", floats(size)),
        ShapeSpec::Circle(r) => format!("{{ circle = {} }}", float(*r)),
        ShapeSpec::Polygon(vertices) => {
            let vs: Vec<String> = vertices.iter().map(|v| floats(v)).collect();
            format!("{{ polygon = [{}] }}", vs.join(", "))
        }
    };
    line(out, "shape", &shape);
    if let Some(pose) = &obstacle.pose {
        line(out, "pose", &floats(pose));
    }
    if let Some(motion) = &obstacle.motion {
        let inner = match motion {
            MotionSpec::Waypoints(w) => {
                let poses: Vec<String> = w.poses.iter().map(|p| floats(p)).collect();
                let mut s = format!("waypoints = {{ times = {}, poses = [{}]", floats(&w.times), poses.join(", "));
                if let Some(after) = w.after {
                    let name = match after {
                        AfterSpec::Hold => "hold",
                        AfterSpec::Loop => "loop",
                        AfterSpec::Pingpong => "pingpong",
                    };
                    let _ = write!(s, ", after = \"{name}\"");
                }
                s + " }"
            }
            MotionSpec::Rotate(r) => {
                format!("rotate = {{ pivot = {}, omega = {} }}", floats(&r.pivot), float(r.omega))
            }
            MotionSpec::Linear(l) => {
                let mut s = format!("linear = {{ velocity = {}", floats(&l.velocity));
                if let Some(w) = l.omega {
                    let _ = write!(s, ", omega = {}", float(w));
                }
                s + " }"
            }
            MotionSpec::Sine(m) => {
                let mut s = format!(
                    "sine = {{ axis = {}, amplitude = {}, period = {}",
                    floats(&m.axis),
                    float(m.amplitude),
                    float(m.period)
                );
                if let Some(phase) = m.phase {
                    let _ = write!(s, ", phase = {}", float(phase));
                }
                s + " }"
            }
        };
        line(out, "motion", &format!("{{ {inner} }}"));
    }
}

fn line(out: &mut String, key: &str, value: &str) {
    let _ = writeln!(out, "{key} = {value}");
}

/// A TOML basic string with escapes (toml's own formatting).
fn string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

/// A TOML float that reads back to the same `f64` (Rust's shortest
/// round-trip form always has a `.` or an exponent, which TOML requires).
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".to_owned() } else { "-inf".to_owned() }
    } else {
        format!("{x:?}")
    }
}

fn floats(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| float(x)).collect();
    format!("[{}]", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{LinearSpec, RotateSpec, SineSpec, WaypointsSpec, WorldSpec};

    #[test]
    fn floats_read_back_exactly() {
        for x in [0.0, -0.0, 1.0, 0.1, 1e-7, 1e22, -3.25, std::f64::consts::PI, 123456789.125] {
            let text = format!("x = {}", float(x));
            let v: toml::Table = toml::from_str(&text).unwrap();
            assert_eq!(v["x"].as_float().unwrap().to_bits(), x.to_bits(), "{text}");
        }
    }

    #[test]
    fn every_kind_round_trips() {
        let spec = ScenarioSpec {
            name: "x/\"quoted\"".into(),
            description: "two\nlines".into(),
            robot: "unicycle1".into(),
            start: vec![1.0, 1.0, 0.0],
            goal: vec![2.0, 2.0, 1.5],
            goal_tolerance: Some(0.25),
            notes: Some("n".into()),
            paper_cost: Some(14.4),
            timing: Some("t".into()),
            earliest_arrival: Some(30.5),
            witness: Some("w.json".into()),
            static_witness: Some("w.static.json".into()),
            world: WorldSpec { min: vec![0.0, 0.0], max: vec![5.0, 5.0] },
            obstacles: vec![
                ObstacleSpec { shape: ShapeSpec::Box(vec![1.0, 0.5]), pose: Some(vec![1.0, 2.0, 0.3]), motion: None },
                ObstacleSpec {
                    shape: ShapeSpec::Circle(0.25),
                    pose: Some(vec![3.0, 3.0, 0.0]),
                    motion: Some(MotionSpec::Rotate(RotateSpec { pivot: vec![3.0, 2.0], omega: 0.4 })),
                },
                ObstacleSpec {
                    shape: ShapeSpec::Polygon(vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]]),
                    pose: None,
                    motion: Some(MotionSpec::Waypoints(WaypointsSpec {
                        times: vec![0.0, 8.0],
                        poses: vec![vec![3.0, 1.0, 0.0], vec![3.0, 5.0, 0.0]],
                        after: Some(AfterSpec::Pingpong),
                    })),
                },
                ObstacleSpec {
                    shape: ShapeSpec::Box(vec![1.0, 0.3]),
                    pose: Some(vec![0.0, 0.0, 0.0]),
                    motion: Some(MotionSpec::Linear(LinearSpec { velocity: vec![0.5, 0.0], omega: Some(0.1) })),
                },
                ObstacleSpec {
                    shape: ShapeSpec::Box(vec![1.0, 0.3]),
                    pose: Some(vec![0.0, 0.0, 0.0]),
                    motion: Some(MotionSpec::Sine(SineSpec {
                        axis: vec![0.0, 1.0],
                        amplitude: 1.0,
                        period: 4.0,
                        phase: None,
                    })),
                },
            ],
        };
        let text = spec.to_toml_string();
        let back = ScenarioSpec::from_toml_str(&text, "rt.toml").unwrap();
        assert_eq!(back, spec, "{text}");
    }
}
