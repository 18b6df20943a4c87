//! The SVG picture of a run, drawn with plotters: maps of the workspace
//! (obstacles, regions, cells of the witness, the planned path and the
//! simulated trajectory, start, end and direction), then the state and the
//! input against time, inputs against their bounds and goal visits marked.
//!
//! A 2-D run has one map; a 3-D run the three projections side by side; a
//! 1-D run is drawn as position against time; `axes` picks one projection.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{draw_legend, line_key};
use crate::geometry::Shape;
use crate::spec::Problem;
use crate::synth::Run;

const MAP: u32 = 440;
const SERIES: u32 = 250;
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];
const TRAJECTORY: RGBColor = RGBColor(214, 39, 40);
const PLANNED: RGBColor = RGBColor(90, 90, 90);
const OBSTACLE: RGBColor = RGBColor(120, 120, 120);
const CELL: RGBColor = RGBColor(170, 170, 200);
/// Most points drawn per line; longer runs are thinned evenly.
const MAX_POINTS: usize = 3000;

/// Why a picture could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// The projection names an axis the problem does not have.
    #[error("--axes {0},{1}: the workspace has axes 1 to {2}, and the two must differ")]
    Axes(usize, usize, usize),
    /// The drawing library failed.
    #[error("drawing failed: {0}")]
    Drawing(String),
}

fn drawing<E: std::fmt::Debug>(e: E) -> PictureError {
    PictureError::Drawing(format!("{e:?}"))
}

/// The picture as SVG text, with the default projections.
///
/// # Errors
/// Only if the drawing library fails.
pub fn picture(problem: &Problem, run: &Run) -> Result<String, PictureError> {
    picture_on(problem, run, "run", None)
}

/// The picture as SVG text, titled `title`; `axes` (1-based) picks one
/// projection of a workspace of two or more axes.
///
/// # Errors
/// An axis outside the workspace, or a failure of the drawing library.
pub fn picture_on(
    problem: &Problem,
    run: &Run,
    title: &str,
    axes: Option<(usize, usize)>,
) -> Result<String, PictureError> {
    let d = problem.dims;
    if let Some(axes) = axes {
        check_axes(axes, d)?;
    }
    let projections: Vec<(usize, usize)> = match axes {
        Some((i, j)) => vec![(i - 1, j - 1)],
        None if d == 1 => vec![],
        None if d == 3 => vec![(0, 1), (0, 2), (1, 2)],
        None => vec![(0, 1)],
    };
    let panels = projections.len().max(1) as u32;
    let width = (MAP * panels).max(2 * MAP);
    let height = MAP + 2 * SERIES + 30;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let root = root
            .titled(
                &format!("{title}: {}", run.verdict.verdict()),
                ("sans-serif", 18),
            )
            .map_err(drawing)?;
        let (top, bottom) = root.split_vertically(MAP);
        match projections.as_slice() {
            [] => position_against_time(&top, problem, run)?,
            [(i, j)] => {
                // A square map, and what the run achieved beside it.
                let (left, right) = top.split_horizontally(MAP);
                map(&left, problem, run, *i, *j)?;
                notes(&right, run)?;
            }
            many => {
                for (area, &(i, j)) in top.split_evenly((1, many.len())).iter().zip(many) {
                    map(area, problem, run, i, j)?;
                }
            }
        }
        if let Some(t) = &run.trajectory {
            let (states, inputs) = bottom.split_vertically(SERIES);
            let entries = problem.dims * problem.order;
            let state = Series {
                caption: "state against time (dashed: goal visits)",
                y_desc: "state (units, units/s, ...)".into(),
                rows: &t.states,
                names: (0..entries).map(|c| state_name(c, problem.dims)).collect(),
                bounds: None,
            };
            series(&states, problem, run, &state)?;
            let input = Series {
                caption: "input against time (dotted: the bounds of U)",
                y_desc: format!("input u = y^({}) ", problem.order),
                rows: &t.inputs,
                names: (0..problem.dims).map(|c| format!("u{}", c + 1)).collect(),
                bounds: problem.input.as_box(),
            };
            series(&inputs, problem, run, &input)?;
        }
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

/// Words wrapped to lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let line = lines.last_mut().expect("one line");
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(word.to_string());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The run's answer and figures as text, wrapped to the panel.
fn notes(area: &DrawingArea<SVGBackend, Shift>, run: &Run) -> Result<(), PictureError> {
    let mut lines = vec![run.verdict.verdict().to_string()];
    lines.extend(wrap(&run.reason, 62));
    if let Some(m) = run.motion {
        lines.extend(wrap(&format!("motion: {}", m.describe()), 62));
    }
    if let Some(c) = &run.check {
        if let (Some(first), Some((lo, hi))) = (c.all_visited_at.first(), c.cycle_time) {
            lines.push(format!(
                "cycle time: first {first:.2} s, min {lo:.2} s, max {hi:.2} s"
            ));
        }
        if let Some(clearance) = c.clearance {
            lines.push(format!(
                "clearance: at least {clearance:.4} from every obstacle"
            ));
        }
        for d in &c.deadlines {
            lines.extend(wrap(
                &match (d.holds, d.met_at) {
                    (true, Some(t)) => format!("deadline {}: met at {t:.2} s", d.constraint),
                    (true, None) => format!("deadline {}: holds", d.constraint),
                    (false, _) => format!("deadline {}: MISSED", d.constraint),
                },
                62,
            ));
        }
        lines.push(format!(
            "verification: {}",
            if c.verified() {
                "passed"
            } else {
                "not verified"
            }
        ));
    }
    if let Some(f) = &run.failure {
        lines.extend(wrap(&format!("failure: {f}"), 62));
    }
    let style = ("sans-serif", 12).into_font().color(&BLACK);
    for (k, line) in lines.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (16, 40 + 18 * k as i32),
            style.clone(),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}

/// Checks a projection given as two axes counted from 1.
///
/// # Errors
/// An axis outside `1..=dims`, or the same axis twice.
pub fn check_axes((i, j): (usize, usize), dims: usize) -> Result<(), PictureError> {
    if i == j || i == 0 || j == 0 || i > dims || j > dims {
        return Err(PictureError::Axes(i, j, dims));
    }
    Ok(())
}

fn axis_name(j: usize) -> String {
    format!("y{}", j + 1)
}

/// The bounds of a shape along two axes: its box, or the box of its vertices.
fn bounds(shape: &Shape, dims: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    match shape {
        Shape::Box(b) => Some((b.lo.clone(), b.hi.clone())),
        Shape::Polytope(_) => {
            let v = vertices(shape, dims);
            if v.is_empty() {
                return None;
            }
            let lo = (0..dims)
                .map(|j| v.iter().map(|p| p[j]).fold(f64::INFINITY, f64::min))
                .collect();
            let hi = (0..dims)
                .map(|j| v.iter().map(|p| p[j]).fold(f64::NEG_INFINITY, f64::max))
                .collect();
            Some((lo, hi))
        }
    }
}

/// The vertices of a polytope of up to 3 axes (every choice of `dims` facets
/// whose planes meet in one feasible point); of a box, its corners.
fn vertices(shape: &Shape, dims: usize) -> Vec<Vec<f64>> {
    match shape {
        Shape::Box(b) => (0..1usize << dims)
            .map(|mask| {
                (0..dims)
                    .map(|j| if mask >> j & 1 == 1 { b.hi[j] } else { b.lo[j] })
                    .collect()
            })
            .collect(),
        Shape::Polytope(p) if dims <= 3 && p.h.len() <= 64 => {
            let m = p.h.len();
            let mut out = Vec::new();
            let mut choose = vec![0usize; dims];
            fn next(c: &mut [usize], m: usize) -> bool {
                let d = c.len();
                for i in (0..d).rev() {
                    if c[i] < m - d + i {
                        c[i] += 1;
                        for k in i + 1..d {
                            c[k] = c[k - 1] + 1;
                        }
                        return true;
                    }
                }
                false
            }
            if m < dims {
                return out;
            }
            for (i, c) in choose.iter_mut().enumerate() {
                *c = i;
            }
            loop {
                let a = nalgebra::DMatrix::from_fn(dims, dims, |r, c| p.h[choose[r]][c]);
                let b = nalgebra::DVector::from_fn(dims, |r, _| p.k[choose[r]]);
                if let Some(x) = a.lu().solve(&b) {
                    let x: Vec<f64> = x.iter().copied().collect();
                    let feasible = p.h.iter().zip(&p.k).all(|(row, k)| {
                        row.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>()
                            <= k + 1e-9 * (1.0 + k.abs())
                    });
                    if feasible && x.iter().all(|v| v.is_finite()) {
                        out.push(x);
                    }
                }
                if !next(&mut choose, m) {
                    break;
                }
            }
            out
        }
        Shape::Polytope(_) => vec![],
    }
}

/// The convex hull of points in the plane, counter-clockwise (monotone chain).
fn hull(mut points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut lower: Vec<(f64, f64)> = Vec::new();
    for &p in &points {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(f64, f64)> = Vec::new();
    for &p in points.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The outline of a shape projected to axes (i, j).
fn outline(shape: &Shape, dims: usize, i: usize, j: usize) -> Vec<(f64, f64)> {
    hull(vertices(shape, dims).iter().map(|v| (v[i], v[j])).collect())
}

fn thinned<T: Clone>(items: &[T]) -> Vec<T> {
    let stride = items.len().div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<T> = items.iter().step_by(stride).cloned().collect();
    if let Some(last) = items.last() {
        if !(items.len() - 1).is_multiple_of(stride) {
            out.push(last.clone());
        }
    }
    out
}

/// The workspace's extent along axes (i, j), padded a little.
fn extent(problem: &Problem, i: usize, j: usize) -> ((f64, f64), (f64, f64)) {
    let d = problem.dims;
    let (lo, hi) = bounds(&problem.workspace, d).unwrap_or((vec![-10.0; d], vec![10.0; d]));
    let pad = |a: f64, b: f64| {
        let m = (b - a).abs().max(1e-9) * 0.02;
        (a - m, b + m)
    };
    (pad(lo[i], hi[i]), pad(lo[j], hi[j]))
}

fn map(
    area: &DrawingArea<SVGBackend, Shift>,
    problem: &Problem,
    run: &Run,
    i: usize,
    j: usize,
) -> Result<(), PictureError> {
    let d = problem.dims;
    let ((x0, x1), (y0, y1)) = extent(problem, i, j);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} against {}", axis_name(j), axis_name(i)),
            ("sans-serif", 14),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("{} (workspace units)", axis_name(i)))
        .y_desc(axis_name(j))
        .draw()
        .map_err(drawing)?;
    let shape_of = |s: &Shape| outline(s, d, i, j);
    chart
        .draw_series(std::iter::once(Polygon::new(
            shape_of(&problem.workspace),
            RGBColor(250, 250, 250).filled(),
        )))
        .map_err(drawing)?;
    if let Some(w) = run.witness() {
        let series = match &w.plane {
            // The plane's cells, closed outlines of their vertices (d = 2).
            Some(lasso) => {
                let outlines: Vec<Vec<(f64, f64)>> = lasso
                    .prefix
                    .iter()
                    .chain(&lasso.cycle)
                    .filter_map(|c| {
                        let mut v: Vec<(f64, f64)> = c
                            .approx_vertices()?
                            .into_iter()
                            .map(|[x, y]| (x, y))
                            .collect();
                        v.push(*v.first()?);
                        Some(v)
                    })
                    .collect();
                chart.draw_series(
                    outlines
                        .into_iter()
                        .map(|v| PathElement::new(v, CELL.stroke_width(1))),
                )
            }
            None => chart.draw_series(w.prefix.iter().chain(&w.cycle).map(|c| {
                Rectangle::new(
                    [(c.lo[i], c.lo[j]), (c.hi[i], c.hi[j])],
                    CELL.stroke_width(1),
                )
            })),
        };
        series
            .map_err(drawing)?
            .label("cells of the witness")
            .legend(|(x, y)| Rectangle::new([(x, y - 4), (x + 14, y + 4)], CELL.stroke_width(1)));
    }
    for (k, g) in problem.regions.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let points = shape_of(&g.shape);
        chart
            .draw_series(std::iter::once(Polygon::new(
                points.clone(),
                colour.mix(0.3).filled(),
            )))
            .map_err(drawing)?;
        let mut closed = points.clone();
        closed.extend(points.first().copied());
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                colour.stroke_width(1),
            )))
            .map_err(drawing)?;
    }
    chart
        .draw_series(
            problem
                .obstacles
                .iter()
                .map(|o| Polygon::new(shape_of(&o.shape), OBSTACLE.mix(0.75).filled())),
        )
        .map_err(drawing)?
        .label("obstacle")
        .legend(|(x, y)| {
            Rectangle::new([(x, y - 4), (x + 14, y + 4)], OBSTACLE.mix(0.75).filled())
        });
    // Names last, over the shapes: at the top-left corner of each region.
    for (k, g) in problem.regions.iter().enumerate() {
        if let Some((lo, hi)) = bounds(&g.shape, d) {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(std::iter::once(Text::new(
                    g.name.clone(),
                    (lo[i], hi[j]),
                    ("sans-serif", 11).into_font().color(&colour.mix(1.0)),
                )))
                .map_err(drawing)?;
        }
    }
    for o in &problem.obstacles {
        if let Some((lo, hi)) = bounds(&o.shape, d) {
            chart
                .draw_series(std::iter::once(Text::new(
                    o.name.clone(),
                    ((lo[i] + hi[i]) / 2.0, (lo[j] + hi[j]) / 2.0),
                    ("sans-serif", 10).into_font().color(&BLACK),
                )))
                .map_err(drawing)?;
        }
    }
    if let Some(p) = &run.polyline {
        let points: Vec<(f64, f64)> = p
            .prefix
            .iter()
            .chain(&p.cycle)
            .map(|w| (w.point[i], w.point[j]))
            .collect();
        chart
            .draw_series(DashedLineSeries::new(
                points.clone(),
                6,
                4,
                PLANNED.stroke_width(1),
            ))
            .map_err(drawing)?
            .label("planned path")
            .legend(line_key(PLANNED, 1));
        chart
            .draw_series(points.iter().map(|&q| Circle::new(q, 2, PLANNED.filled())))
            .map_err(drawing)?;
    }
    if let Some(t) = &run.trajectory {
        let points: Vec<(f64, f64)> = thinned(&t.states).iter().map(|x| (x[i], x[j])).collect();
        chart
            .draw_series(arrows(&points, (x1 - x0, y1 - y0)))
            .map_err(drawing)?;
        trace(&mut chart, &points)?;
    }
    let start = problem.start();
    mark_start(&mut chart, (start[i], start[j]))?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 11).map_err(drawing)?;
    Ok(())
}

/// The simulated trajectory, with a cross at its end.
fn trace(
    chart: &mut ChartContext<'_, SVGBackend, Plane>,
    points: &[(f64, f64)],
) -> Result<(), PictureError> {
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            TRAJECTORY.stroke_width(2),
        ))
        .map_err(drawing)?
        .label("simulated trajectory")
        .legend(line_key(TRAJECTORY, 2));
    if let Some(&end) = points.last() {
        chart
            .draw_series(std::iter::once(Cross::new(end, 6, BLACK.stroke_width(2))))
            .map_err(drawing)?
            .label("end")
            .legend(|(x, y)| Cross::new((x + 7, y), 4, BLACK.stroke_width(2)));
    }
    Ok(())
}

/// The start, a black dot.
fn mark_start(
    chart: &mut ChartContext<'_, SVGBackend, Plane>,
    start: (f64, f64),
) -> Result<(), PictureError> {
    chart
        .draw_series(std::iter::once(Circle::new(start, 5, BLACK.filled())))
        .map_err(drawing)?
        .label("start")
        .legend(|(x, y)| Circle::new((x + 7, y), 4, BLACK.filled()));
    Ok(())
}

/// Arrowheads along a path, about twelve, pointing the way it goes; their
/// size is a fraction of the plot's extent `span`.
fn arrows(points: &[(f64, f64)], span: (f64, f64)) -> Vec<PathElement<(f64, f64)>> {
    let n = points.len();
    if n < 3 {
        return vec![];
    }
    let step = (n / 12).max(1);
    (step..n)
        .step_by(step)
        .filter_map(|k| {
            let (a, b) = (points[k - 1], points[k]);
            // In units of the extent, so that arrows look alike on both axes.
            let (dx, dy) = ((b.0 - a.0) / span.0, (b.1 - a.1) / span.1);
            let len = dx.hypot(dy);
            if len < 1e-12 {
                return None;
            }
            let (ux, uy) = (dx / len, dy / len);
            let size = 0.018;
            let wing = |side: f64| {
                (
                    b.0 + (-ux * size + side * -uy * size * 0.6) * span.0,
                    b.1 + (-uy * size + side * ux * size * 0.6) * span.1,
                )
            };
            Some(PathElement::new(
                vec![wing(1.0), b, wing(-1.0)],
                TRAJECTORY.stroke_width(2),
            ))
        })
        .collect()
}

/// The instants at which the trajectory enters each region the task names.
fn visits(problem: &Problem, run: &Run) -> Vec<(usize, f64)> {
    let Some(t) = &run.trajectory else {
        return vec![];
    };
    let d = problem.dims;
    let named = problem.task_atoms();
    let mut out = Vec::new();
    for (k, g) in problem.regions.iter().enumerate() {
        if !named.contains(&g.name) {
            continue;
        }
        let mut was = false;
        let mut count = 0;
        for (s, x) in t.states.iter().enumerate() {
            let now = g.shape.contains(&x[..d]);
            if now && !was && count < 40 {
                out.push((k, s as f64 * t.dt));
                count += 1;
            }
            was = now;
        }
    }
    out
}

/// Names of the state entries: y1, y1', y1'' ... in the benchmark's order.
fn state_name(index: usize, dims: usize) -> String {
    let (derivative, axis) = (index / dims, index % dims);
    match derivative {
        0 => axis_name(axis),
        1..=3 => format!("{}{}", axis_name(axis), "'".repeat(derivative)),
        n => format!("{}^({n})", axis_name(axis)),
    }
}

fn value_range(rows: &[Vec<f64>], extra: &[f64]) -> (f64, f64) {
    let (lo, hi) = rows
        .iter()
        .flatten()
        .chain(extra)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = (hi - lo).abs().max(1e-9) * 0.05;
    (lo - pad, hi + pad)
}

type Plane = Cartesian2d<RangedCoordf64, RangedCoordf64>;

fn series_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    caption: &str,
    y_desc: &str,
    duration: f64,
    range: (f64, f64),
) -> Result<ChartContext<'a, SVGBackend<'b>, Plane>, PictureError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 14))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..duration.max(1e-9), range.0..range.1)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc("time t (s)")
        .y_desc(y_desc)
        .draw()
        .map_err(drawing)?;
    Ok(chart)
}

/// Vertical lines at each goal visit, labelled once per goal.
fn mark_visits(
    chart: &mut ChartContext<'_, SVGBackend, Plane>,
    problem: &Problem,
    run: &Run,
    range: (f64, f64),
) -> Result<(), PictureError> {
    let mut labelled = std::collections::BTreeSet::new();
    for (k, t) in visits(problem, run) {
        let colour = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(DashedLineSeries::new(
                vec![(t, range.0), (t, range.1)],
                3,
                3,
                colour.stroke_width(1),
            ))
            .map_err(drawing)?;
        if labelled.insert(k) {
            chart
                .draw_series(std::iter::once(Text::new(
                    problem.regions[k].name.clone(),
                    (t, range.1),
                    ("sans-serif", 10).into_font().color(&colour),
                )))
                .map_err(drawing)?;
        }
    }
    Ok(())
}

/// One panel of time series: a line per entry of `rows`, named `names`,
/// with `bounds` (per entry) dotted when given.
struct Series<'a> {
    caption: &'static str,
    y_desc: String,
    rows: &'a [Vec<f64>],
    names: Vec<String>,
    bounds: Option<&'a crate::geometry::BoxRegion>,
}

fn series(
    area: &DrawingArea<SVGBackend, Shift>,
    problem: &Problem,
    run: &Run,
    panel: &Series,
) -> Result<(), PictureError> {
    let Some(t) = &run.trajectory else {
        return Ok(());
    };
    let duration = t.duration();
    let limits: Vec<f64> = panel
        .bounds
        .iter()
        .flat_map(|b| b.lo.iter().chain(&b.hi).copied())
        .collect();
    let range = value_range(panel.rows, &limits);
    let mut chart = series_chart(area, panel.caption, &panel.y_desc, duration, range)?;
    let rows = thinned(&panel.rows.iter().enumerate().collect::<Vec<_>>());
    for (c, name) in panel.names.iter().enumerate() {
        let colour = PALETTE[c % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|(k, x)| (*k as f64 * t.dt, x[c])),
                colour.stroke_width(1),
            ))
            .map_err(drawing)?
            .label(name)
            .legend(line_key(colour, 2));
        if let Some(b) = panel.bounds {
            for v in [b.lo[c], b.hi[c]] {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(0.0, v), (duration, v)],
                        2,
                        3,
                        colour.stroke_width(1),
                    ))
                    .map_err(drawing)?;
            }
        }
    }
    mark_visits(&mut chart, problem, run, range)?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 10).map_err(drawing)?;
    Ok(())
}

/// A 1-D run: position against time, regions as bands across the plot.
fn position_against_time(
    area: &DrawingArea<SVGBackend, Shift>,
    problem: &Problem,
    run: &Run,
) -> Result<(), PictureError> {
    let ((y0, y1), _) = extent(problem, 0, 0);
    let duration = run.trajectory.as_ref().map_or(1.0, |t| t.duration());
    let mut chart = series_chart(
        area,
        "position y1 against time (bands: regions and obstacles)",
        "y1 (workspace units)",
        duration,
        (y0, y1),
    )?;
    let regions = problem.regions.iter().enumerate().map(|(k, g)| {
        (
            g,
            PALETTE[k % PALETTE.len()].mix(0.3),
            PALETTE[k % PALETTE.len()],
        )
    });
    let obstacles = problem
        .obstacles
        .iter()
        .map(|o| (o, OBSTACLE.mix(0.75), BLACK));
    for (region, fill, ink) in regions.chain(obstacles) {
        let Some((lo, hi)) = bounds(&region.shape, 1) else {
            continue;
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, lo[0]), (duration, hi[0])],
                fill.filled(),
            )))
            .map_err(drawing)?;
        chart
            .draw_series(std::iter::once(Text::new(
                region.name.clone(),
                (0.0, hi[0]),
                ("sans-serif", 11).into_font().color(&ink),
            )))
            .map_err(drawing)?;
    }
    if let Some(t) = &run.trajectory {
        let points: Vec<(f64, f64)> = thinned(&t.states.iter().enumerate().collect::<Vec<_>>())
            .iter()
            .map(|(k, x)| (*k as f64 * t.dt, x[0]))
            .collect();
        trace(&mut chart, &points)?;
    }
    mark_start(&mut chart, (0.0, problem.start()[0]))?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 11).map_err(drawing)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_and_its_centre_is_the_square() {
        let h = hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
        ]);
        assert_eq!(h.len(), 4);
        assert!(!h.contains(&(0.5, 0.5)));
    }

    #[test]
    fn vertices_of_a_triangle() {
        let triangle = Shape::Polytope(crate::geometry::Polytope {
            h: vec![vec![-1.0, 0.0], vec![0.0, -1.0], vec![1.0, 1.0]],
            k: vec![0.0, 0.0, 1.0],
        });
        let mut v = vertices(&triangle, 2);
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(v, vec![vec![0.0, 0.0], vec![0.0, 1.0], vec![1.0, 0.0]]);
    }

    #[test]
    fn state_entries_are_named_by_axis_and_derivative() {
        assert_eq!(state_name(0, 2), "y1");
        assert_eq!(state_name(3, 2), "y2'");
        assert_eq!(state_name(9, 2), "y2^(4)");
    }
}
