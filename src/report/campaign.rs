//! SVG plots of a campaign, drawn with plotters: decision time (log scale)
//! against output dimension times integrators, against goals and against
//! obstacles, each trial marked by its outcome; and the total score per
//! controller with its failed and undeclared trials counted.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::trials::TrialSummary;

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// How a trial ended, as its marker shows it.
#[derive(Clone, Copy, PartialEq)]
enum Outcome {
    /// Declared realizable and every goal reached in time, no collision.
    Met,
    /// Declared realizable, then a collision or a goal not reached (-1).
    Failed,
    /// Not declared realizable (declared unrealizable, or no decision): 0.
    NotDeclared,
}

fn outcome(r: &TrialSummary) -> Outcome {
    match (r.realizable, r.satisfied) {
        (true, true) => Outcome::Met,
        (true, false) => Outcome::Failed,
        (false, _) => Outcome::NotDeclared,
    }
}

/// A trial in a scatter plot: x, decision time, outcome.
type Point = (f64, f64, Outcome);

fn scatter(title: &str, x_label: &str, series: &[(&str, Vec<Point>)]) -> Result<String, String> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| (p.0, p.1)))
        .collect();
    let xmax = all.iter().map(|p| p.0).fold(1.0, f64::max) * 1.05 + 0.5;
    let floor = 1e-7;
    let ymin = all
        .iter()
        .map(|p| p.1.max(floor))
        .fold(f64::INFINITY, f64::min)
        .min(1e-1)
        .log10()
        .floor();
    let ymax = all
        .iter()
        .map(|p| p.1.max(floor))
        .fold(0.0, f64::max)
        .max(1.0)
        .log10()
        .ceil();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 15))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..xmax, (10f64.powf(ymin)..10f64.powf(ymax)).log_scale())
            .map_err(|e| format!("{e:?}"))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("decision time (s, log scale)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| format!("{e:?}"))?;
        for (k, (name, points)) in series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let at = |p: &Point| (p.0, p.1.max(floor));
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| p.2 == Outcome::Met)
                        .map(|p| Circle::new(at(p), 3, c.mix(0.6).filled())),
                )
                .map_err(|e| format!("{e:?}"))?
                .label(format!("{name}: met"))
                .legend(move |(x, y)| Circle::new((x + 6, y), 3, c.mix(0.6).filled()));
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| p.2 == Outcome::Failed)
                        .map(|p| Cross::new(at(p), 5, c.stroke_width(2))),
                )
                .map_err(|e| format!("{e:?}"))?
                .label(format!("{name}: failed (-1)"))
                .legend(move |(x, y)| Cross::new((x + 6, y), 4, c.stroke_width(2)));
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| p.2 == Outcome::NotDeclared)
                        .map(|p| TriangleMarker::new(at(p), 4, c.stroke_width(1))),
                )
                .map_err(|e| format!("{e:?}"))?
                .label(format!("{name}: not declared realizable (0)"))
                .legend(move |(x, y)| TriangleMarker::new((x + 6, y), 4, c.stroke_width(1)));
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 10)
            .map_err(|e| format!("{e:?}"))?;
        root.present().map_err(|e| format!("{e:?}"))?;
    }
    Ok(svg)
}

fn bars(results: &[(&str, Vec<TrialSummary>)]) -> Result<String, String> {
    let totals: Vec<(String, f64)> = results
        .iter()
        .map(|(name, rows)| {
            let failed = rows
                .iter()
                .filter(|r| outcome(r) == Outcome::Failed)
                .count();
            let skipped = rows
                .iter()
                .filter(|r| outcome(r) == Outcome::NotDeclared)
                .count();
            (
                format!("{name} ({failed} at -1, {skipped} at 0)"),
                rows.iter().map(|r| r.score).sum(),
            )
        })
        .collect();
    let top = totals.iter().map(|t| t.1).fold(1.0, f64::max) * 1.15;
    let bottom = totals.iter().map(|t| t.1).fold(0.0, f64::min) * 1.15;
    // Segments of 0..m are m + 1; one controller takes the first of two.
    let n = totals.len().max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
        let mut chart = ChartBuilder::on(&root)
            .caption("total score per controller", ("sans-serif", 15))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(72)
            .build_cartesian_2d((0..(n - 1).max(1)).into_segmented(), bottom..top)
            .map_err(|e| format!("{e:?}"))?;
        let names: Vec<String> = totals.iter().map(|t| t.0.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("controller (trials scored -1, trials scored 0)")
            .y_desc("total score (sum of dims x integrators / decision time)")
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(k) => names.get(*k).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .draw()
            .map_err(|e| format!("{e:?}"))?;
        chart
            .draw_series(totals.iter().enumerate().map(|(k, (_, total))| {
                let c = COLOURS[k % COLOURS.len()];
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(k), 0.0),
                        (SegmentValue::Exact(k + 1), *total),
                    ],
                    c.mix(0.8).filled(),
                );
                bar.set_margin(0, 0, 30, 30);
                bar
            }))
            .map_err(|e| format!("{e:?}"))?;
        chart
            .draw_series(totals.iter().enumerate().map(|(k, (_, total))| {
                let centred = ("sans-serif", 12)
                    .into_font()
                    .into_text_style(&root)
                    .pos(Pos::new(HPos::Center, VPos::Bottom));
                Text::new(
                    format!("{total:.1}"),
                    (SegmentValue::CenterOf(k), *total),
                    centred,
                )
            }))
            .map_err(|e| format!("{e:?}"))?;
        root.present().map_err(|e| format!("{e:?}"))?;
    }
    Ok(svg)
}

/// The plots of a campaign, as (file name, SVG text).
///
/// # Errors
/// Only if the drawing library fails (its message).
pub fn campaign_plots(
    results: &[(&str, Vec<TrialSummary>)],
) -> Result<Vec<(String, String)>, String> {
    let by = |f: fn(&TrialSummary) -> f64| -> Vec<(&str, Vec<Point>)> {
        results
            .iter()
            .map(|(name, rows)| {
                (
                    *name,
                    rows.iter()
                        .map(|r| (f(r), r.decision_time, outcome(r)))
                        .collect(),
                )
            })
            .collect()
    };
    Ok(vec![
        (
            "decision-vs-size.svg".into(),
            scatter(
                "decision time against output dimension x integrators",
                "output dimension x integrators",
                &by(|r| (r.dims * r.order) as f64),
            )?,
        ),
        (
            "decision-vs-goals.svg".into(),
            scatter(
                "decision time against goals",
                "goals",
                &by(|r| r.goals as f64),
            )?,
        ),
        (
            "decision-vs-obstacles.svg".into(),
            scatter(
                "decision time against obstacles",
                "obstacles",
                &by(|r| r.obstacles as f64),
            )?,
        ),
        ("score.svg".into(), bars(results)?),
    ])
}
