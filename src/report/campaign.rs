//! SVG plots of a campaign: decision time against output dimension times
//! integrators, against goals and against obstacles (log scale), and the
//! total score per controller.

use std::fmt::Write;

use crate::trials::TrialSummary;

const COLOURS: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];

fn scatter(title: &str, x_label: &str, series: &[(&str, Vec<(f64, f64)>)]) -> String {
    let (w, h, m) = (520.0, 320.0, 55.0);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let xmax = all.iter().map(|p| p.0).fold(1.0, f64::max);
    let logs: Vec<f64> = all.iter().map(|p| p.1.max(1e-7).log10()).collect();
    let ymin = logs
        .iter()
        .copied()
        .fold(f64::MAX, f64::min)
        .floor()
        .min(-1.0);
    let ymax = logs
        .iter()
        .copied()
        .fold(f64::MIN, f64::max)
        .ceil()
        .max(ymin + 1.0);
    let px = |x: f64| m + x / xmax * (w - 2.0 * m);
    let py = |y: f64| h - m - (y.max(1e-7).log10() - ymin) / (ymax - ymin) * (h - 2.0 * m);
    let mut s = format!("<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n<text x='{}' y='18' text-anchor='middle' font-size='13'>{title}</text>\n", w / 2.0);
    let _ = writeln!(s, "<line x1='{m}' y1='{}' x2='{}' y2='{}' stroke='black'/><line x1='{m}' y1='{m}' x2='{m}' y2='{}' stroke='black'/>", h - m, w - m, h - m, h - m);
    for e in (ymin as i32)..=(ymax as i32) {
        let y = py(10f64.powi(e));
        let _ = writeln!(s, "<text x='{}' y='{}' text-anchor='end'>1e{e} s</text><line x1='{m}' y1='{y}' x2='{}' y2='{y}' stroke='#eee'/>", m - 4.0, y + 4.0, w - m);
    }
    let _ = writeln!(
        s,
        "<text x='{}' y='{}' text-anchor='middle'>{x_label}</text>",
        w / 2.0,
        h - 15.0
    );
    // About eight whole-number ticks along x.
    let step = (xmax / 8.0).ceil().max(1.0);
    let mut tick = 0.0;
    while tick <= xmax {
        let _ = writeln!(
            s,
            "<text x='{:.1}' y='{}' text-anchor='middle'>{tick}</text>",
            px(tick),
            h - m + 14.0
        );
        tick += step;
    }
    for (k, (name, points)) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        for (x, y) in points {
            let _ = writeln!(
                s,
                "<circle cx='{:.1}' cy='{:.1}' r='2.5' fill='{c}' fill-opacity='0.6'/>",
                px(*x),
                py(*y)
            );
        }
        let _ = writeln!(
            s,
            "<text x='{}' y='{}' fill='{c}'>{name}</text>",
            w - m - 90.0,
            m + 14.0 * k as f64
        );
    }
    s.push_str("</svg>\n");
    s
}

fn bars(totals: &[(&str, f64)]) -> String {
    let (w, h, m) = (420.0, 280.0, 50.0);
    let top = totals.iter().map(|t| t.1.abs()).fold(1.0, f64::max);
    let zero = h / 2.0;
    let mut s = format!("<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n<text x='{}' y='18' text-anchor='middle' font-size='13'>total score per controller</text>\n<line x1='{m}' y1='{zero}' x2='{}' y2='{zero}' stroke='black'/>\n", w / 2.0, w - m);
    let width = (w - 2.0 * m) / totals.len().max(1) as f64;
    for (k, (name, total)) in totals.iter().enumerate() {
        let height = total.abs() / top * (h / 2.0 - m);
        let y = if *total >= 0.0 { zero - height } else { zero };
        let x = m + k as f64 * width + width * 0.2;
        let _ = writeln!(s, "<rect x='{x:.1}' y='{y:.1}' width='{:.1}' height='{height:.1}' fill='{}'/><text x='{:.1}' y='{}' text-anchor='middle'>{name}: {total:.1}</text>", width * 0.6, COLOURS[k % COLOURS.len()], x + width * 0.3, h - 15.0);
    }
    s.push_str("</svg>\n");
    s
}

/// The plots of a campaign, as (file name, SVG text).
pub fn campaign_plots(results: &[(&str, Vec<TrialSummary>)]) -> Vec<(String, String)> {
    let by = |f: fn(&TrialSummary) -> f64| -> Vec<(&str, Vec<(f64, f64)>)> {
        results
            .iter()
            .map(|(name, rows)| {
                (
                    *name,
                    rows.iter().map(|r| (f(r), r.decision_time)).collect(),
                )
            })
            .collect()
    };
    vec![
        (
            "decision-vs-size.svg".into(),
            scatter(
                "decision time against output dimension x integrators",
                "dims x integrators",
                &by(|r| (r.dims * r.order) as f64),
            ),
        ),
        (
            "decision-vs-goals.svg".into(),
            scatter(
                "decision time against goals",
                "goals",
                &by(|r| r.goals as f64),
            ),
        ),
        (
            "decision-vs-obstacles.svg".into(),
            scatter(
                "decision time against obstacles",
                "obstacles",
                &by(|r| r.obstacles as f64),
            ),
        ),
        (
            "score.svg".into(),
            bars(
                &results
                    .iter()
                    .map(|(n, rows)| (*n, rows.iter().map(|r| r.score).sum()))
                    .collect::<Vec<_>>(),
            ),
        ),
    ]
}
