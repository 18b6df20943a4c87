//! Checks a run report against the problem it claims to solve: the report's
//! own instance, period, Xinit and labels must be the problem's; its rows must
//! follow the period from the decision on; its declaration must be
//! realizable; and the formula must be evaluated, and hold, on complete
//! cycles of the trajectory. Only then is the run VALID.

use crate::control::Model;
use crate::geometry::Shape;
use crate::record::{self, RunReport, RUN_REPORT_VERSION};
use crate::spec::{self, Problem, Region};

use super::trajectory::{verify_trajectory, Stepping, TrajectoryCheck};

/// The verdict on a run report.
#[derive(Clone, Debug, PartialEq)]
pub enum RunCheck {
    /// The run belongs to the problem, meets every constraint, and the formula
    /// holds on its complete cycles.
    Valid(TrajectoryCheck),
    /// Why not (the first reasons found).
    Invalid(Vec<String>),
}

/// Largest difference allowed between a row's stamp and the one the period
/// gives (stamps are rounded to the nanosecond).
const STAMP_TOLERANCE_NS: u64 = 1_000;

/// Checks a run report against `problem`.
///
/// # Errors
/// Rows of the wrong width or with non-finite numbers: the file is not a run
/// report of this problem's shape (bad input, not a verdict).
pub fn verify_run_report(
    problem: &Problem,
    report: &RunReport,
) -> Result<RunCheck, record::RowError> {
    let mut why = Vec::new();
    let fields = &report.chainsynth;
    if report.version != RUN_REPORT_VERSION {
        why.push(format!(
            "the report's version is {}; this verifier knows version {RUN_REPORT_VERSION}",
            report.version
        ));
    }
    if let Err(e) = same_instance(problem, &report.record.problem_instance) {
        why.push(format!("the report's problem_instance is not FILE's: {e}"));
    }
    if fields.formula != problem.task() {
        why.push(format!(
            "the run is for `{}`, not `{}`",
            fields.formula,
            problem.task()
        ));
    }
    if fields.verdict != crate::certificate::Verdict::Realizable
        || report.record.realizable != Some(true)
    {
        why.push(format!(
            "the report declares {} (realizable: {:?}); a run needs a proven realizable answer",
            fields.verdict, report.record.realizable
        ));
    }
    let period = problem.period.unwrap_or(crate::synth::DEFAULT_PERIOD);
    if fields.dt != period {
        why.push(format!(
            "the report's period is {} s; the problem's is {period} s",
            fields.dt
        ));
    }
    let Some(rows) = report
        .record
        .trajectory
        .as_deref()
        .filter(|r| !r.is_empty())
    else {
        why.push("the report holds no trajectory rows".into());
        return Ok(RunCheck::Invalid(why));
    };
    why.extend(stamp_errors(report, rows, period));
    let (states, inputs) = record::samples(rows, &problem.init, problem.dims)?;
    let cycles = fields.cycle_starts.clone().unwrap_or_default();
    let complete_cycles = cycles.windows(2).all(|w| w[0] < w[1])
        && cycles.len() >= 2
        && cycles.last().is_some_and(|&c| c < states.len());
    if !complete_cycles {
        why.push(format!(
            "cycle_starts {cycles:?} do not mark a complete cycle within the {} samples, so the formula cannot be evaluated",
            states.len()
        ));
    }
    let stepping = match fields.model {
        Model::Euler => Stepping::Euler,
        Model::Zoh => Stepping::Zoh,
    };
    let check = verify_trajectory(problem, &states, &inputs, period, stepping, &cycles);
    for v in check.violations.iter().take(10) {
        why.push(format!("sample {}: {}", v.sample, v.what));
    }
    if check.violations.len() > 10 {
        why.push(format!(
            "... and {} more violations",
            check.violations.len() - 10
        ));
    }
    if complete_cycles {
        match check.formula_holds {
            Some(true) if check.periodic => {}
            Some(true) => why.push(
                "the last cycle does not end in the state it began with, so repeating it is not what the run does"
                    .into(),
            ),
            _ => why.push("the formula does not hold on the run's word".into()),
        }
    }
    for d in check.deadlines.iter().filter(|d| !d.holds) {
        why.push(format!(
            "{} does not hold: {}",
            d.constraint,
            d.why.as_deref().unwrap_or("not met")
        ));
    }
    Ok(if why.is_empty() {
        RunCheck::Valid(check)
    } else {
        RunCheck::Invalid(why)
    })
}

/// Stamps: start <= decision, row k at decision + (k + 1) dt.
fn stamp_errors(report: &RunReport, rows: &[record::Row], dt: f64) -> Vec<String> {
    let start = report.record.start_time.nanos();
    let Some(decision) = report.record.decision_time.and_then(|s| s.nanos()) else {
        return vec!["the report has no valid decision_time".into()];
    };
    if start.is_none_or(|s| s > decision) {
        return vec!["the decision_time precedes the start_time".into()];
    }
    for (k, row) in rows.iter().enumerate() {
        // In integer nanoseconds: a stamp since 1970 has more digits than a
        // double holds exactly.
        let after = ((k + 1) as f64 * dt * 1e9).round() as i128;
        let expected = i128::from(decision) + after;
        let off = row
            .stamp
            .nanos()
            .map_or(i128::MAX, |n| (i128::from(n) - expected).abs());
        if off > i128::from(STAMP_TOLERANCE_NS) {
            return vec![format!(
                "row {k} is stamped [{}, {}]; the period puts it {after} ns after the decision",
                row.stamp.0, row.stamp.1,
            )];
        }
    }
    Vec::new()
}

/// Whether the embedded instance is the problem's world: the same dimension,
/// order, Xinit, period, workspace, input set, and labelled regions.
fn same_instance(problem: &Problem, instance: &serde_json::Value) -> Result<(), String> {
    let embedded = spec::from_json("problem_instance", &instance.to_string())
        .map_err(|e| format!("it does not read as an instance ({})", e.render_plain()))?;
    let same_shape = |a: &Shape, b: &Shape| a.to_polytope() == b.to_polytope();
    let same_regions = |a: &[Region], b: &[Region]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| x.name == y.name && same_shape(&x.shape, &y.shape))
    };
    let differences = [
        (embedded.dims != problem.dims, "output dimension"),
        (embedded.order != problem.order, "order"),
        (embedded.init != problem.init, "Xinit"),
        (embedded.period != problem.period, "period"),
        (!same_shape(&embedded.workspace, &problem.workspace), "Y"),
        (!same_shape(&embedded.input, &problem.input), "U"),
        (!same_regions(&embedded.regions, &problem.regions), "goals"),
        (
            !same_regions(&embedded.obstacles, &problem.obstacles),
            "obstacles",
        ),
    ];
    let differ: Vec<&str> = differences
        .iter()
        .filter(|(d, _)| *d)
        .map(|(_, what)| *what)
        .collect();
    if differ.is_empty() {
        Ok(())
    } else {
        Err(format!("its {} differ", differ.join(", ")))
    }
}
