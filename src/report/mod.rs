//! Output files: the run report (an fmrbenchmark trial record plus
//! chainsynth's fields), reading it back for `verify`, and SVG pictures.

mod campaign;
mod svg;

pub use campaign::campaign_plots;
pub use svg::picture;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::control::Model;
use crate::product::Realizability;
use crate::spec::{self, Problem};
use crate::synth::Run;

/// The benchmark's trajectory rows: `[sec, nsec, u_1..u_d, x_1..x_(d r)]`.
pub fn trajectory_rows(run: &Run) -> Vec<Vec<f64>> {
    let Some(t) = &run.trajectory else {
        return Vec::new();
    };
    t.states
        .iter()
        .zip(&t.inputs)
        .enumerate()
        .map(|(k, (x, u))| {
            let time = k as f64 * t.dt;
            let sec = time.floor();
            let nsec = ((time - sec) * 1e9).round().min(999_999_999.0);
            let mut row = vec![sec, nsec];
            row.extend_from_slice(u);
            row.extend_from_slice(x);
            row
        })
        .collect()
}

/// The word for an answer.
pub fn verdict_word(v: &Realizability) -> &'static str {
    match v {
        Realizability::Realizable(_) => "REALIZABLE",
        Realizability::Unrealizable(_) => "UNREALIZABLE",
        Realizability::Unknown(_) => "UNKNOWN",
    }
}

/// The run report of `synth -o`.
pub fn run_report(problem: &Problem, run: &Run, model: Model) -> Value {
    let instance: Value = serde_json::from_str(&spec::to_json(problem)).unwrap_or(Value::Null);
    let duration = run
        .trajectory
        .as_ref()
        .map_or(0.0, |t| (t.states.len().saturating_sub(1)) as f64 * t.dt);
    json!({
        "version": 0,
        "duration": duration,
        "start_time": 0.0,
        "problem_instance": instance,
        "decision_time": run.timings.decision_seconds(),
        "realizable": matches!(run.verdict, Realizability::Realizable(_)),
        "trajectory": trajectory_rows(run),
        "chainsynth": {
            "verdict": verdict_word(&run.verdict),
            "reason": run.reason,
            "formula": problem.formula.to_string(),
            "model": model,
            "dt": run.dt,
            "timings": run.timings,
            "stats": run.stats,
            "witness": run.witness(),
            "polyline": run.polyline,
            "gain": run.gain,
            "cycle_starts": run.trajectory.as_ref().map(|t| t.cycle_starts.clone()),
            "verification": run.check,
            "failure": run.failure,
        }
    })
}

/// What `verify` needs from a run report.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RunFile {
    /// Rows `[sec, nsec, u.., x..]`.
    pub trajectory: Vec<Vec<f64>>,
    /// chainsynth's fields.
    pub chainsynth: RunFields,
}

/// The chainsynth fields `verify` reads.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct RunFields {
    /// Stepping model of the rows.
    pub model: Model,
    /// Sample period.
    pub dt: f64,
    /// Formula the run is for.
    pub formula: String,
    /// Where the cycles begin.
    #[serde(default)]
    pub cycle_starts: Option<Vec<usize>>,
}

/// States and inputs, one per sample.
pub type Samples = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Splits rows into states and inputs for a problem of dimension d and order r.
pub fn split_rows(rows: &[Vec<f64>], d: usize, r: usize) -> Result<Samples, String> {
    let width = 2 + d + d * r;
    let mut states = Vec::with_capacity(rows.len());
    let mut inputs = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        if row.len() != width {
            return Err(format!("trajectory row {k} has {} entries; expected {width} (sec, nsec, {d} inputs, {} states)", row.len(), d * r));
        }
        if row.iter().any(|v| !v.is_finite()) {
            return Err(format!("trajectory row {k} holds a non-finite number"));
        }
        inputs.push(row[2..2 + d].to_vec());
        states.push(row[2 + d..].to_vec());
    }
    Ok((states, inputs))
}
