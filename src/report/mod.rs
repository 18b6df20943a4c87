//! Output files: the run report (an fmrbenchmark trial record plus
//! chainsynth's fields), reading it back for `verify`, and SVG pictures.

mod campaign;
mod svg;

pub use campaign::campaign_plots;
pub use svg::{check_axes, picture, picture_on, PictureError};

use plotters::coord::CoordTranslate;
use plotters::prelude::*;
use serde::Serialize;
use serde_json::{json, Value};

use crate::certificate::Certificate;
use crate::control::Model;
use crate::product::Realizability;
use crate::record::{self, RunFields, RunReport, TrialRecord};
use crate::spec::{self, Problem};
use crate::synth::{Checked, Run};

/// The instance as version-0 JSON (geometry, Xinit and period: the
/// instance format has no other formula than the benchmark's).
pub fn instance_value(problem: &Problem) -> Value {
    serde_json::from_str(&spec::to_json(problem)).expect("to_json writes valid JSON")
}

/// The run report of `synth -o`: the trial record in dynamaestro's layout
/// (rows from the decision on, the hold included) plus chainsynth's fields.
/// A run that was not simulated has no `trajectory` key.
pub fn run_report(problem: &Problem, run: &Run, model: Model) -> RunReport {
    let trajectory = run
        .trajectory
        .as_ref()
        .map(|t| record::rows(&t.states, &t.inputs, t.dt, run.decision_time));
    let duration = run
        .trajectory
        .as_ref()
        .map_or(0, |t| t.duration().ceil() as u64);
    let mut details = serde_json::Map::new();
    let mut put = |key: &str, value: Value| {
        details.insert(key.to_string(), value);
    };
    put("timings", json!(run.timings));
    put("stats", json!(run.stats));
    put("witness", json!(run.witness()));
    put("polyline", json!(run.polyline));
    put("gain", json!(run.gain));
    put("motion", json!(run.motion));
    put("verification", json!(run.check));
    RunReport {
        version: record::RUN_REPORT_VERSION,
        record: TrialRecord {
            duration,
            start_time: run.start_time,
            problem_instance: instance_value(problem),
            decision_time: Some(run.decision_time),
            realizable: Some(matches!(run.verdict, Realizability::Realizable(_))),
            trajectory,
        },
        chainsynth: RunFields {
            verdict: run.verdict.verdict(),
            reason: run.reason.clone(),
            formula: problem.task(),
            model,
            dt: run.dt,
            hold_steps: run.hold_steps,
            cycle_starts: run.trajectory.as_ref().map(|t| t.cycle_starts.clone()),
            failure: run.failure.as_ref().map(ToString::to_string),
            details,
        },
    }
}

/// What `check --certificate` writes: the certificate of the answer, or,
/// for a timed task proven realizable by its run, that run's report (which
/// `verify` checks like `synth -o`'s).
#[derive(Serialize)]
#[serde(untagged)]
pub enum Evidence {
    /// A lasso of cells, a refutation, or nothing for an unknown answer.
    Certificate(Box<Certificate>),
    /// The verified run of a timed task.
    Run(Box<RunReport>),
}

/// The evidence of an answer of [`crate::synth::check`].
pub fn evidence(problem: &Problem, checked: &Checked) -> Evidence {
    match &checked.run {
        Some(run) if run.verified() => {
            Evidence::Run(Box::new(run_report(problem, run, Model::Euler)))
        }
        _ => Evidence::Certificate(Box::new(Certificate::new(problem, &checked.verdict))),
    }
}

/// The legend box every plot here draws: white, framed, at `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_size: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .draw()
}

/// A legend key: a short line in `colour`.
fn line_key(colour: RGBColor, width: u32) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(width))
}
