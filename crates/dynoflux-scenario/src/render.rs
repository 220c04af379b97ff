//! SVG pictures of a scenario (and optionally a trajectory) at a few times,
//! one panel per time side by side, like the rows of the paper's Fig. 1.
//!
//! Colours: world box outlined black; static obstacles grey; moving obstacles
//! orange at the panel's time; the robot footprint at the start green and at
//! the goal red (outlines); the trajectory as a faint trace of the whole path,
//! a stronger line up to the panel's time, and the robot footprint (blue) at
//! the panel's time with fainter footprints 0.5 s and 1 s before it. Each
//! panel is labelled `t = ... s`. Everything outside the world box is clipped.
//! The SVG is written by hand (no plotting library): plain elements, no
//! scripts, no external resources.

use std::fmt::Write as _;

use dynoflux_collision::Shape;
use dynoflux_dynamics::Footprint;

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;

/// Duration [s] spread over the default panels when there is no trajectory.
pub const DEFAULT_RENDER_HORIZON: f64 = 20.0;

/// The default panel times: 4 times evenly spread over `[0, T]`, both ends
/// included, where `T` is the trajectory's duration, or
/// [`DEFAULT_RENDER_HORIZON`] (20 s) without a trajectory or for one of zero length.
pub fn default_times(trajectory: Option<&Trajectory>) -> Vec<f64> {
    let horizon = trajectory.map(Trajectory::duration).filter(|d| *d > 0.0).unwrap_or(DEFAULT_RENDER_HORIZON);
    (0..4).map(|i| horizon * i as f64 / 3.0).collect()
}

const PANEL_MAX_W: f64 = 360.0;
const PANEL_MAX_H: f64 = 300.0;
const MARGIN: f64 = 12.0;
const LABEL_H: f64 = 22.0;
const TITLE_H: f64 = 22.0;

const STATIC_FILL: &str = "#9e9e9e";
const MOVING_FILL: &str = "#f28e2b";
const START_COLOUR: &str = "#2ca02c";
const GOAL_COLOUR: &str = "#d62728";
const PATH_COLOUR: &str = "#1f77b4";

/// The SVG document: one panel per entry of `times` [s] (if `times` is
/// empty, [`default_times`]); non-finite times are drawn as t = 0.
pub fn render_svg(scenario: &Scenario, trajectory: Option<&Trajectory>, times: &[f64]) -> String {
    let times: Vec<f64> = if times.is_empty() { default_times(trajectory) } else { times.to_vec() };
    let times: Vec<f64> = times.into_iter().map(|t| if t.is_finite() { t } else { 0.0 }).collect();
    let world = scenario.world();
    let (lo, hi) = (world.min(), world.max());
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let scale = (PANEL_MAX_W / w).min(PANEL_MAX_H / h);
    let (pw, ph) = (w * scale, h * scale);
    let cell_w = pw + 2.0 * MARGIN;
    let total_w = cell_w * times.len() as f64;
    let total_h = TITLE_H + LABEL_H + ph + 2.0 * MARGIN;
    // Trajectories that belong to another robot are not drawn (their states would not fit the model).
    let trajectory = trajectory.filter(|t| t.robot == scenario.robot() && t.validate("").is_ok());

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="sans-serif">"#,
        num(total_w),
        num(total_h),
        num(total_w),
        num(total_h)
    );
    let _ = writeln!(svg, r#"<rect x="0" y="0" width="{}" height="{}" fill="white"/>"#, num(total_w), num(total_h));
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" font-size="15" font-weight="bold">{}</text>"#,
        num(MARGIN),
        num(TITLE_H - 6.0),
        escape(scenario.name())
    );
    for (p, &t) in times.iter().enumerate() {
        let ox = p as f64 * cell_w + MARGIN;
        let oy = TITLE_H + LABEL_H + MARGIN;
        let map = Map { ox, oy, lo, hi_y: hi[1], scale };
        let _ = writeln!(svg, r#"<g id="panel{p}">"#);
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="13">t = {} s</text>"#,
            num(ox),
            num(oy - 8.0),
            format_time(t)
        );
        let _ = writeln!(
            svg,
            r#"<clipPath id="clip{p}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            num(ox),
            num(oy),
            num(pw),
            num(ph)
        );
        let _ = writeln!(svg, r##"<g clip-path="url(#clip{p})">"##);
        let _ = writeln!(
            svg,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#fcfcfc"/>"##,
            num(ox),
            num(oy),
            num(pw),
            num(ph)
        );
        for o in world.obstacles() {
            let fill = if o.is_static() { STATIC_FILL } else { MOVING_FILL };
            draw_shape(&mut svg, &map, o.shape(), o.pose_at(t), fill);
        }
        let model = scenario.model();
        draw_footprint(&mut svg, &map, &model.footprint(scenario.start()), "none", START_COLOUR, 1.0);
        draw_footprint(&mut svg, &map, &model.footprint(scenario.goal()), "none", GOAL_COLOUR, 1.0);
        if let Some(traj) = trajectory {
            let all: Vec<[f64; 2]> = traj.states.iter().map(|x| [x[0], x[1]]).collect();
            polyline(&mut svg, &map, &all, 1.5, 0.3);
            let k_now = state_index(traj, t);
            polyline(&mut svg, &map, &all[..=k_now], 2.0, 0.9);
            for (back, opacity) in [(1.0, 0.2), (0.5, 0.35)] {
                if t - back >= 0.0 {
                    let k = state_index(traj, t - back);
                    if k < k_now {
                        draw_footprint(
                            &mut svg,
                            &map,
                            &model.footprint(&traj.states[k]),
                            PATH_COLOUR,
                            PATH_COLOUR,
                            opacity,
                        );
                    }
                }
            }
            draw_footprint(&mut svg, &map, &model.footprint(&traj.states[k_now]), PATH_COLOUR, "#0b3d66", 0.75);
        }
        let _ = writeln!(svg, "</g>");
        let _ = writeln!(
            svg,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black" stroke-width="1.5"/>"#,
            num(ox),
            num(oy),
            num(pw),
            num(ph)
        );
        let _ = writeln!(svg, "</g>");
    }
    svg.push_str("</svg>\n");
    svg
}

/// World-to-pixel mapping of one panel (y flipped: world y up, SVG y down).
struct Map {
    ox: f64,
    oy: f64,
    lo: [f64; 2],
    hi_y: f64,
    scale: f64,
}

impl Map {
    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (self.ox + (p[0] - self.lo[0]) * self.scale, self.oy + (self.hi_y - p[1]) * self.scale)
    }
}

/// The index of the trajectory state at time `t` [s] (nearest, clamped to the ends).
fn state_index(traj: &Trajectory, t: f64) -> usize {
    let k = (t / traj.dt).round();
    if k.is_nan() || k <= 0.0 { 0 } else { (k as usize).min(traj.states.len() - 1) }
}

fn draw_shape(svg: &mut String, map: &Map, shape: &Shape, pose: [f64; 3], fill: &str) {
    match shape {
        Shape::Circle { radius } => {
            let (cx, cy) = map.px([pose[0], pose[1]]);
            let _ = writeln!(
                svg,
                r##"<circle cx="{}" cy="{}" r="{}" fill="{fill}" stroke="#444" stroke-width="0.5"/>"##,
                num(cx),
                num(cy),
                num(radius * map.scale)
            );
        }
        _ => polygon(svg, map, &shape.vertices_at(pose), fill, "#444", 1.0, 0.5),
    }
}

fn draw_footprint(svg: &mut String, map: &Map, fp: &Footprint, fill: &str, stroke: &str, opacity: f64) {
    for part in fp.parts() {
        let (s, c) = part.pose[2].sin_cos();
        let (hx, hy) = (0.5 * part.size[0], 0.5 * part.size[1]);
        let corners: Vec<[f64; 2]> = [[hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]]
            .iter()
            .map(|v| [part.pose[0] + c * v[0] - s * v[1], part.pose[1] + s * v[0] + c * v[1]])
            .collect();
        polygon(svg, map, &corners, fill, stroke, opacity, 1.5);
    }
}

fn polygon(svg: &mut String, map: &Map, pts: &[[f64; 2]], fill: &str, stroke: &str, opacity: f64, width: f64) {
    let points: Vec<String> = pts
        .iter()
        .map(|&p| {
            let (x, y) = map.px(p);
            format!("{},{}", num(x), num(y))
        })
        .collect();
    let _ = writeln!(
        svg,
        r#"<polygon points="{}" fill="{fill}" fill-opacity="{}" stroke="{stroke}" stroke-width="{}"/>"#,
        points.join(" "),
        num(opacity),
        num(width)
    );
}

fn polyline(svg: &mut String, map: &Map, pts: &[[f64; 2]], width: f64, opacity: f64) {
    if pts.len() < 2 {
        return;
    }
    let points: Vec<String> = pts
        .iter()
        .map(|&p| {
            let (x, y) = map.px(p);
            format!("{},{}", num(x), num(y))
        })
        .collect();
    let _ = writeln!(
        svg,
        r#"<polyline points="{}" fill="none" stroke="{PATH_COLOUR}" stroke-width="{}" stroke-opacity="{}"/>"#,
        points.join(" "),
        num(width),
        num(opacity)
    );
}

/// A pixel coordinate with two decimals (trailing zeros kept: valid SVG numbers).
fn num(x: f64) -> String {
    if x.is_finite() { format!("{x:.2}") } else { "0".to_owned() }
}

fn format_time(t: f64) -> String {
    let s = format!("{t:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" { "0".to_owned() } else { s.to_owned() }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_times_spread_over_the_horizon() {
        assert_eq!(default_times(None), vec![0.0, 20.0 / 3.0, 40.0 / 3.0, 20.0]);
        let t =
            Trajectory::new(dynoflux_dynamics::RobotKind::Unicycle1, vec![vec![0.0; 3]; 31], vec![vec![0.0; 2]; 30]);
        let d = default_times(Some(&t));
        assert_eq!(d.len(), 4);
        assert!((d[3] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn time_labels_are_short() {
        assert_eq!(format_time(0.0), "0");
        assert_eq!(format_time(6.666666), "6.67");
        assert_eq!(format_time(10.0), "10");
        assert_eq!(format_time(2.5), "2.5");
    }
}
