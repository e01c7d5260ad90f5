//! Pictures of runs as SVG: trajectories with landmarks and 2σ ellipses, and ANEES over time
//! with its χ² band. Plain SVG written here rather than through plotters, whose text layout
//! needs system fonts that a bare build machine may lack.

use crate::vehicle::{MonteCarlo, RunResult, World};
use std::fmt::Write;

const SIZE: f64 = 800.0;
const MARGIN: f64 = 40.0;

/// Maps world metres to SVG pixels with equal scales and y up.
struct Frame {
    min: [f64; 2],
    scale: f64,
    height: f64,
}

impl Frame {
    fn around(points: impl Iterator<Item = [f64; 2]>) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
        let scale = (SIZE - 2.0 * MARGIN) / span;
        Self {
            min: lo,
            scale,
            height: (hi[1] - lo[1]) * scale + 2.0 * MARGIN,
        }
    }

    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (
            MARGIN + (p[0] - self.min[0]) * self.scale,
            self.height - MARGIN - (p[1] - self.min[1]) * self.scale,
        )
    }
}

fn polyline(out: &mut String, frame: &Frame, points: &[[f64; 2]], colour: &str) {
    let coords: Vec<String> = points
        .iter()
        .map(|&p| {
            let (x, y) = frame.px(p);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    writeln!(
        out,
        r#"<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{}"/>"#,
        coords.join(" ")
    )
    .unwrap();
}

/// True (black) and estimated (blue) trajectories, true landmarks (black crosses) and estimated
/// landmarks (red dots) with their 2σ covariance ellipses.
pub fn trajectory_svg(world: &World, run: &RunResult) -> String {
    let truth: Vec<[f64; 2]> = run.log.iter().map(|s| [s.truth[0], s.truth[1]]).collect();
    let estimate: Vec<[f64; 2]> = run
        .log
        .iter()
        .map(|s| [s.estimate[0], s.estimate[1]])
        .collect();
    let frame = Frame::around(
        truth
            .iter()
            .chain(&estimate)
            .chain(&world.landmarks)
            .copied()
            .chain(run.landmarks.iter().map(|l| l.0)),
    );
    let mut out = String::new();
    writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{SIZE}" height="{:.0}" font-family="sans-serif" font-size="12">"#, frame.height).unwrap();
    writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#).unwrap();
    polyline(&mut out, &frame, &truth, "black");
    polyline(&mut out, &frame, &estimate, "royalblue");
    for &m in &world.landmarks {
        let (x, y) = frame.px(m);
        writeln!(
            out,
            r#"<path d="M{:.1},{:.1}h8M{:.1},{:.1}v8" stroke="black" stroke-width="1.5"/>"#,
            x - 4.0,
            y,
            x,
            y - 4.0
        )
        .unwrap();
    }
    for ((m, _), c) in run.landmarks.iter().zip(&run.landmark_covariances) {
        let (x, y) = frame.px(*m);
        // 2σ ellipse from the eigen-decomposition of the 2×2 covariance.
        let (a, b, d) = (c[0][0], c[0][1], c[1][1]);
        let mean = 0.5 * (a + d);
        let root = (0.25 * (a - d).powi(2) + b * b).sqrt();
        let (l1, l2) = ((mean + root).max(0.0), (mean - root).max(0.0));
        let angle = 0.5 * (2.0 * b).atan2(a - d);
        let (rx, ry) = (2.0 * l1.sqrt() * frame.scale, 2.0 * l2.sqrt() * frame.scale);
        writeln!(out, r#"<ellipse cx="{x:.1}" cy="{y:.1}" rx="{rx:.2}" ry="{ry:.2}" transform="rotate({:.2} {x:.1} {y:.1})" fill="none" stroke="red"/>"#, -angle.to_degrees()).unwrap();
        writeln!(
            out,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="2.5" fill="red"/>"#
        )
        .unwrap();
    }
    writeln!(out, r#"<text x="{MARGIN}" y="20">true (black) and estimated (blue) path; landmarks: true +, estimated • with 2σ ellipses</text>"#).unwrap();
    out.push_str("</svg>\n");
    out
}

/// Mean pose NEES per observation step over the runs, with the two-sided 95 % band.
pub fn anees_svg(runs: &MonteCarlo, band: (f64, f64)) -> String {
    let steps = runs.runs.iter().map(|r| r.log.len()).max().unwrap_or(0);
    let curve: Vec<[f64; 2]> = (0..steps)
        .filter_map(|k| runs.mean_nees(k).map(|(m, _)| [k as f64, m]))
        .collect();
    let top = curve.iter().map(|p| p[1]).fold(band.1 * 1.5, f64::max);
    let (w, h) = (SIZE, 400.0);
    let px = |p: [f64; 2]| {
        (
            MARGIN + p[0] / steps.max(1) as f64 * (w - 2.0 * MARGIN),
            h - MARGIN - p[1] / top * (h - 2.0 * MARGIN),
        )
    };
    let mut out = String::new();
    writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#).unwrap();
    writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#).unwrap();
    for (level, label) in [(band.0, "2.5 %"), (band.1, "97.5 %")] {
        let (_, y) = px([0.0, level]);
        writeln!(out, r#"<line x1="{MARGIN}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="grey" stroke-dasharray="4 3"/><text x="{:.1}" y="{:.1}">{label} ({level:.3})</text>"#, w - MARGIN, w - MARGIN - 90.0, y - 3.0).unwrap();
    }
    let coords: Vec<String> = curve
        .iter()
        .map(|&p| {
            let (x, y) = px(p);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    writeln!(
        out,
        r#"<polyline fill="none" stroke="royalblue" stroke-width="1.5" points="{}"/>"#,
        coords.join(" ")
    )
    .unwrap();
    writeln!(out, r#"<text x="{MARGIN}" y="20">pose ANEES over {} runs against observation step (0 to {steps})</text>"#, runs.runs.len()).unwrap();
    out.push_str("</svg>\n");
    out
}
