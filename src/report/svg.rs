//! An SVG picture of a run: the workspace projected to its first two axes
//! (obstacles, regions, start, cells used, polyline, trajectory), and time
//! series of state and input below.

use std::fmt::Write;

use crate::geometry::Shape;
use crate::spec::Problem;
use crate::synth::Run;

const WIDTH: f64 = 640.0;
const MAP: f64 = 480.0;
const SERIES: f64 = 160.0;
const PALETTE: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The picture as SVG text.
pub fn picture(problem: &Problem, run: &Run) -> String {
    let d = problem.dims;
    let (ax, ay) = (0, if d > 1 { 1 } else { 0 });
    let bounds = |s: &Shape| -> (Vec<f64>, Vec<f64>) {
        match s {
            Shape::Box(b) => (b.lo.clone(), b.hi.clone()),
            Shape::Polytope(p) => (vec![-10.0; p.dims()], vec![10.0; p.dims()]),
        }
    };
    let (lo, hi) = bounds(&problem.workspace);
    let (x0, x1) = (lo[ax], hi[ax]);
    let (y0, y1) = if d > 1 { (lo[ay], hi[ay]) } else { (-1.0, 1.0) };
    let pad = 30.0;
    let scale = (MAP - 2.0 * pad) / (x1 - x0).max(y1 - y0).max(1e-9);
    let px = |x: f64| pad + (x - x0) * scale;
    let py = |y: f64| MAP - pad - (y - y0) * scale;
    let rect = |s: &Shape, style: &str| -> String {
        let (l, h) = bounds(s);
        let (ly, hy) = if d > 1 { (l[ay], h[ay]) } else { (-0.5, 0.5) };
        format!(
            "<rect x='{:.2}' y='{:.2}' width='{:.2}' height='{:.2}' {style}/>\n",
            px(l[ax]),
            py(hy),
            ((h[ax] - l[ax]) * scale).max(1.0),
            ((hy - ly) * scale).max(1.0)
        )
    };
    let total = MAP + SERIES * 2.0 + 20.0;
    let mut s = format!("<svg xmlns='http://www.w3.org/2000/svg' width='{WIDTH}' height='{total}' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n");
    let _ = write!(
        s,
        "{}",
        rect(&problem.workspace, "fill='#fafafa' stroke='black'")
    );
    if let Some(w) = run.witness() {
        for c in w.prefix.iter().chain(&w.cycle) {
            let shape = Shape::Box(crate::geometry::BoxRegion::new(c.lo.clone(), c.hi.clone()));
            let _ = write!(
                s,
                "{}",
                rect(&shape, "fill='none' stroke='#bbb' stroke-dasharray='2,2'")
            );
        }
    }
    for o in &problem.obstacles {
        let _ = write!(s, "{}", rect(&o.shape, "fill='#555' fill-opacity='0.8'"));
    }
    for (k, g) in problem.regions.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let _ = write!(
            s,
            "{}",
            rect(
                &g.shape,
                &format!("fill='{colour}' fill-opacity='0.3' stroke='{colour}'")
            )
        );
        let (l, h) = bounds(&g.shape);
        let ty = if d > 1 { h[ay] } else { 0.5 };
        let _ = writeln!(
            s,
            "<text x='{:.1}' y='{:.1}'>{}</text>",
            px(l[ax]),
            py(ty) - 3.0,
            escape(&g.name)
        );
    }
    let point = |p: &[f64]| (px(p[ax]), py(if d > 1 { p[ay] } else { 0.0 }));
    if let Some(poly) = &run.polyline {
        let pts: Vec<String> = poly
            .prefix
            .iter()
            .chain(&poly.cycle)
            .map(|w| {
                let (x, y) = point(&w.point);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='#888' stroke-dasharray='5,3' points='{}'/>",
            pts.join(" ")
        );
    }
    if let Some(t) = &run.trajectory {
        let stride = (t.states.len() / 4000).max(1);
        let pts: Vec<String> = t
            .states
            .iter()
            .step_by(stride)
            .map(|x| {
                let (a, b) = point(&x[..d]);
                format!("{a:.1},{b:.1}")
            })
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='#d62728' stroke-width='1.5' points='{}'/>",
            pts.join(" ")
        );
    }
    let (sx, sy) = point(problem.start());
    let _ = writeln!(s, "<circle cx='{sx:.1}' cy='{sy:.1}' r='4' fill='black'/><text x='{:.1}' y='{:.1}'>start</text>", sx + 5.0, sy - 5.0);
    let _ = writeln!(
        s,
        "<text x='{pad}' y='16'>axes {} and {} of {d}; {}</text>",
        ax + 1,
        ay + 1,
        escape(&run.reason)
    );
    if let Some(t) = &run.trajectory {
        series(
            &mut s,
            "state (position, then derivatives)",
            MAP,
            &t.states,
            t.dt,
        );
        series(&mut s, "input", MAP + SERIES + 10.0, &t.inputs, t.dt);
    }
    s.push_str("</svg>\n");
    s
}

fn series(s: &mut String, title: &str, top: f64, rows: &[Vec<f64>], dt: f64) {
    let n = rows.len();
    if n == 0 {
        return;
    }
    let width = rows[0].len();
    let (lo, hi) = rows
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let span = (hi - lo).max(1e-9);
    let left = 40.0;
    let px = |k: usize| left + k as f64 / n as f64 * (WIDTH - left - 10.0);
    let py = |v: f64| top + SERIES - 15.0 - (v - lo) / span * (SERIES - 30.0);
    let _ = writeln!(
        s,
        "<text x='{left}' y='{:.1}'>{title} over {:.1} s</text>",
        top + 10.0,
        n as f64 * dt
    );
    let stride = (n / 1500).max(1);
    for c in 0..width {
        let pts: Vec<String> = (0..n)
            .step_by(stride)
            .map(|k| format!("{:.1},{:.1}", px(k), py(rows[k][c])))
            .collect();
        let _ = writeln!(
            s,
            "<polyline fill='none' stroke='{}' stroke-width='1' points='{}'/>",
            PALETTE[c % PALETTE.len()],
            pts.join(" ")
        );
    }
}
