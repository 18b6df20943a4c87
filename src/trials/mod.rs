//! Benchmark campaigns: trial configurations, the instance generator with the
//! benchmark's distributions, the trial runner, the benchmark's reference
//! controller, scoring, shards and merging; hands trial data to `report`.

pub mod campaign;
mod generate;
mod reference;

pub use generate::{generate, Rng};
pub use reference::reference_lqr;

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::product::Realizability;
use crate::record::{Stamp, TrialRecord};
use crate::sim::SimOptions;
use crate::spec::Problem;
use crate::synth::{synthesize, SynthOptions};
use crate::verify::{verify_trajectory, Stepping};

/// A trial configuration in the benchmark's JSON form (fmrbenchmark
/// `trialconf/*.json`). Bounds are inclusive; `version` and
/// `problem_domain` may be absent, and any other key is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConf {
    /// The format's version: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<u64>,
    /// `integrator_chains`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem_domain: Option<String>,
    /// Number of trials.
    #[serde(default = "default_trials")]
    pub number_trials: u64,
    /// Output dimension range.
    pub output_dim_bounds: [usize; 2],
    /// Number of integrators range.
    pub number_integrators_bounds: [usize; 2],
    /// Goal count range.
    pub number_goals_bounds: [usize; 2],
    /// Obstacle count range.
    pub number_obstacles_bounds: [usize; 2],
    /// Period range, seconds.
    pub period_bounds: [f64; 2],
    /// Y as half-widths per axis (`[10]` is `[-10, 10]` on every axis).
    #[serde(rename = "Y")]
    pub y: Vec<f64>,
    /// U as half-widths per axis.
    #[serde(rename = "U")]
    pub u: Vec<f64>,
    /// Trial duration range, whole seconds (dynamaestro draws an integer).
    #[serde(default = "default_duration")]
    pub duration_bounds: [u64; 2],
    /// chainsynth's extension, absent from the benchmark's files: draw
    /// timed-reach tasks, `G !obstacles & F[0, T_i] goal_i` with each T_i
    /// uniform in these seconds, instead of the surveillance task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadline_bounds: Option<[f64; 2]>,
    /// chainsynth's extension, absent from the benchmark's files: the shape
    /// of goals and obstacles (boxes unless given; others only in 2-D and 3-D).
    #[serde(default, skip_serializing_if = "Shapes::is_boxes")]
    pub shapes: Shapes,
}

/// The shapes the generator draws for goals and obstacles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shapes {
    /// Axis-aligned boxes, as the benchmark's generator draws them.
    #[default]
    Boxes,
    /// The benchmark's boxes, each turned about its centre by a uniform
    /// angle (in space, by a uniformly random rotation).
    RotatedBoxes,
    /// Random convex polygons: 3 to 6 vertices at uniform angles on a
    /// circle (in space, polyhedra of 4 to 8 faces tangent to a sphere).
    Polygons,
}

impl Shapes {
    fn is_boxes(&self) -> bool {
        *self == Shapes::Boxes
    }
}

fn default_duration() -> [u64; 2] {
    [30, 60]
}

fn default_trials() -> u64 {
    1
}

/// Most trials one campaign may hold.
pub const MAX_TRIALS: u64 = 1_000_000;

/// A configuration value that is out of range: the key and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfError {
    /// The offending key.
    pub key: &'static str,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ConfError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl TrialConf {
    /// The benchmark's `mc-small-out3-order3.json` with one trial.
    pub fn mc_small() -> TrialConf {
        TrialConf {
            version: Some(0),
            problem_domain: Some("integrator_chains".into()),
            number_trials: 1,
            output_dim_bounds: [1, 3],
            number_integrators_bounds: [1, 3],
            number_goals_bounds: [1, 10],
            number_obstacles_bounds: [0, 4],
            period_bounds: [0.01, 0.05],
            y: vec![10.0],
            u: vec![1.0],
            duration_bounds: [30, 60],
            deadline_bounds: None,
            shapes: Shapes::Boxes,
        }
    }

    /// Reads a configuration file's text; errors name `name:line:column`.
    ///
    /// # Errors
    /// Invalid JSON, an unknown key, a wrong type, or a value out of range.
    pub fn from_json(name: &str, text: &str) -> Result<TrialConf, String> {
        let conf: TrialConf = serde_json::from_str(text).map_err(|e| {
            format!(
                "{name}:{}:{}: not a trial configuration: {e}",
                e.line(),
                e.column()
            )
        })?;
        conf.validate().map_err(|e| {
            let (line, column) = locate_key(text, e.key);
            format!("{name}:{line}:{column}: {e}")
        })?;
        Ok(conf)
    }

    /// Checks the values: known version and domain, ordered bounds, positive
    /// and finite where they must be, and sizes a trial can hold.
    ///
    /// # Errors
    /// The first value out of range, with its key.
    pub fn validate(&self) -> Result<(), ConfError> {
        let fail = |key: &'static str, message: String| Err(ConfError { key, message });
        if self.version.is_some_and(|v| v != 0) {
            return fail(
                "version",
                format!(
                    "version {} is not 0, the only version of the format",
                    self.version.unwrap_or(0)
                ),
            );
        }
        if let Some(d) = self
            .problem_domain
            .as_deref()
            .filter(|d| *d != "integrator_chains")
        {
            return fail(
                "problem_domain",
                format!("`{d}` is not `integrator_chains`"),
            );
        }
        if !(1..=MAX_TRIALS).contains(&self.number_trials) {
            return fail(
                "number_trials",
                format!("{} is not between 1 and {MAX_TRIALS}", self.number_trials),
            );
        }
        let counts: [(&'static str, [usize; 2], usize, usize); 4] = [
            ("output_dim_bounds", self.output_dim_bounds, 1, 64),
            (
                "number_integrators_bounds",
                self.number_integrators_bounds,
                1,
                64,
            ),
            ("number_goals_bounds", self.number_goals_bounds, 1, 10_000),
            (
                "number_obstacles_bounds",
                self.number_obstacles_bounds,
                0,
                10_000,
            ),
        ];
        for (key, [lo, hi], min, max) in counts {
            if lo > hi {
                return fail(
                    key,
                    format!("the lower bound {lo} exceeds the upper bound {hi}"),
                );
            }
            if lo < min || hi > max {
                return fail(key, format!("bounds must lie in [{min}, {max}]"));
            }
        }
        let [p0, p1] = self.period_bounds;
        if !(p0.is_finite() && p1.is_finite() && 1e-6 <= p0 && p0 <= p1 && p1 <= 1e3) {
            return fail(
                "period_bounds",
                "need 1e-6 <= lower <= upper <= 1000 seconds".into(),
            );
        }
        let [d0, d1] = self.duration_bounds;
        if !(1 <= d0 && d0 <= d1 && d1 <= 1_000_000) {
            return fail(
                "duration_bounds",
                "need 1 <= lower <= upper <= 1000000 seconds".into(),
            );
        }
        if d1 as f64 / p0 > 1e7 {
            return fail(
                "duration_bounds",
                format!("a trial of {d1} s at a period of {p0} s exceeds 1e7 steps"),
            );
        }
        if self.shapes != Shapes::Boxes && ![[2, 2], [3, 3]].contains(&self.output_dim_bounds) {
            return fail(
                "shapes",
                "rotated boxes and polygons are drawn in the plane or in space only: output_dim_bounds must be [2, 2] or [3, 3]".into(),
            );
        }
        if let Some([t0, t1]) = self.deadline_bounds {
            if !(t0.is_finite() && t1.is_finite() && 0.0 <= t0 && t0 <= t1 && t1 <= 1e6) {
                return fail(
                    "deadline_bounds",
                    "need 0 <= lower <= upper <= 1000000 seconds".into(),
                );
            }
        }
        for (key, v, lo) in [("Y", &self.y, 1e-9), ("U", &self.u, 1e-9)] {
            if v.is_empty()
                || v.len() > 64
                || v.iter().any(|x| !(x.is_finite() && lo <= *x && *x <= 1e9))
            {
                return fail(
                    key,
                    format!("need 1 to 64 half-widths, each in [{lo:e}, 1e9]"),
                );
            }
        }
        Ok(())
    }

    /// The half-width of Y (or U) on axis j: the last entry repeats.
    pub fn half_width(v: &[f64], j: usize) -> f64 {
        v[j.min(v.len() - 1)]
    }
}

/// Line and column (1-based) of `"key"` in a JSON text, or 1:1.
fn locate_key(text: &str, key: &str) -> (usize, usize) {
    match text.find(&format!("\"{key}\"")) {
        Some(offset) => crate::syntax::line_column(text, offset),
        None => (1, 1),
    }
}

/// Which controller runs a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Controller {
    /// chainsynth: decide, plan, control.
    Chainsynth,
    /// The benchmark's example: always realizable, LQR to each goal centre in turn.
    ReferenceLqr,
}

impl Controller {
    /// Its name in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Controller::Chainsynth => "chainsynth",
            Controller::ReferenceLqr => "reference-lqr",
        }
    }
}

/// One trial's outcome, as the benchmark's analysis tool reports it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// Trial index.
    pub index: usize,
    /// Declared realizable.
    pub realizable: bool,
    /// No collision, never outside Y, and every goal reached within the duration.
    pub satisfied: bool,
    /// Output dimension.
    pub dims: usize,
    /// Integrators.
    pub order: usize,
    /// Goals.
    pub goals: usize,
    /// Obstacles.
    pub obstacles: usize,
    /// Seconds from the instance to the first input.
    pub decision_time: f64,
    /// Minimum and maximum time to visit every goal once, if it happened.
    pub cycle_time: Option<(f64, f64)>,
    /// The trial's score.
    pub score: f64,
}

/// The benchmark's score of a trial: 0 when not declared realizable (skipped),
/// -1 for a collision or a goal never reached, else `dims * order / decision_time`.
pub fn score(
    realizable: bool,
    satisfied: bool,
    dims: usize,
    order: usize,
    decision_time: f64,
) -> f64 {
    if !realizable {
        0.0
    } else if !satisfied {
        -1.0
    } else {
        (dims * order) as f64 / decision_time.max(1e-9)
    }
}

/// One trial of a data file: dynamaestro's record, plus its index in the
/// campaign (a key the benchmark does not use) so that shards merge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialEntry {
    /// Trial index in the campaign.
    pub index: u64,
    /// The benchmark's fields.
    #[serde(flatten)]
    pub record: TrialRecord,
}

/// A trial's record and its summary.
pub struct TrialResult {
    /// The record.
    pub entry: TrialEntry,
    /// The summary row.
    pub summary: TrialSummary,
}

/// What a controller did in a trial, before it is written down.
struct Outcome {
    start_time: Stamp,
    /// `None`: the controller gave no answer within the trial.
    declared: Option<(bool, Stamp)>,
    states: Vec<Vec<f64>>,
    inputs: Vec<Vec<f64>>,
}

/// Runs one trial of `problem` for `duration` seconds with `controller`.
///
/// chainsynth declares only what it proved: realizable (then it executes,
/// holding the chain at rest until its plan is ready), unrealizable (no
/// trajectory), or nothing when the decision did not finish within the trial.
///
/// # Arguments
/// * `timeout`: seconds the decision may take (at most the trial's duration).
pub fn run_trial(
    index: u64,
    problem: &Problem,
    duration: u64,
    controller: Controller,
    timeout: Option<f64>,
) -> TrialResult {
    let dt = problem.period.unwrap_or(crate::synth::DEFAULT_PERIOD);
    let decision_limit = timeout.map_or(duration as f64, |t| t.min(duration as f64));
    let outcome = match controller {
        Controller::Chainsynth => chainsynth_outcome(problem, duration, decision_limit, dt),
        Controller::ReferenceLqr => {
            let start_time = Stamp::now();
            let started = Instant::now();
            let controller = reference_lqr(problem, dt);
            let decision = start_time.after(started.elapsed().as_secs_f64());
            let (states, inputs) = controller
                .map(|c| c.simulate(problem, duration as f64))
                .unwrap_or_else(|| hold(problem, duration as f64, dt));
            Outcome {
                start_time,
                declared: Some((true, decision)),
                states,
                inputs,
            }
        }
    };
    let declared_realizable = outcome.declared.is_some_and(|(r, _)| r);
    let check = (declared_realizable && !outcome.states.is_empty()).then(|| {
        verify_trajectory(
            problem,
            &outcome.states,
            &outcome.inputs,
            dt,
            Stepping::Euler,
            &[],
        )
    });
    let atoms = problem.formula.atoms();
    let goals = problem
        .regions
        .iter()
        .filter(|g| atoms.contains(&g.name))
        .count();
    // Declared realizable, safe, every goal visited at least once in the
    // trial, and every deadline of a timed-reach task met.
    let satisfied = check.as_ref().is_some_and(|c| {
        c.violations.is_empty()
            && (goals == 0 || !c.all_visited_at.is_empty())
            && c.deadlines.iter().all(|d| d.holds)
    });
    let record = TrialRecord {
        duration,
        start_time: outcome.start_time,
        problem_instance: crate::report::instance_value(problem),
        decision_time: outcome.declared.map(|(_, at)| at),
        realizable: outcome.declared.map(|(r, _)| r),
        trajectory: declared_realizable.then(|| {
            let decision = outcome.declared.map_or(outcome.start_time, |(_, at)| at);
            crate::record::rows(&outcome.states, &outcome.inputs, dt, decision)
        }),
    };
    let decision_time = record.decision_seconds().unwrap_or(f64::NAN);
    let summary = TrialSummary {
        index: index as usize,
        realizable: declared_realizable,
        satisfied,
        dims: problem.dims,
        order: problem.order,
        goals: problem.regions.len(),
        obstacles: problem.obstacles.len(),
        decision_time,
        cycle_time: check.and_then(|c| c.cycle_time),
        score: score(
            declared_realizable,
            satisfied,
            problem.dims,
            problem.order,
            decision_time,
        ),
    };
    TrialResult {
        entry: TrialEntry { index, record },
        summary,
    }
}

fn chainsynth_outcome(problem: &Problem, duration: u64, decision_limit: f64, dt: f64) -> Outcome {
    let mut options = SynthOptions {
        sim: SimOptions {
            duration: Some(duration as f64),
            ..SimOptions::default()
        },
        ..SynthOptions::default()
    };
    // The trial ends after its duration: so does the decision, or sooner.
    options.decide.deadline =
        Some(Instant::now() + std::time::Duration::from_secs_f64(decision_limit.max(0.0)));
    let run = synthesize(problem, &options);
    let declared = match run.verdict {
        Realizability::Realizable(_) => Some((true, run.decision_time)),
        Realizability::Unrealizable(_) => Some((false, run.decision_time)),
        Realizability::Unknown(_) => None,
    };
    let (states, inputs) = match run.trajectory {
        Some(t) => (t.states, t.inputs),
        // Proven realizable but no run was made: execution began, and the
        // chain stays held at rest for the rest of the trial.
        None if declared.is_some_and(|(r, _)| r) => hold(
            problem,
            duration as f64 - run.timings.decision_seconds(),
            dt,
        ),
        None => (Vec::new(), Vec::new()),
    };
    Outcome {
        start_time: run.start_time,
        declared,
        states,
        inputs,
    }
}

/// The chain held at its initial state with input 0 for `seconds`.
fn hold(problem: &Problem, seconds: f64, dt: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let steps = (seconds.max(0.0) / dt).round() as usize + 1;
    (
        vec![problem.init.clone(); steps],
        vec![vec![0.0; problem.dims]; steps],
    )
}

/// Which trials of `count` belong to shard `i` of `n`: those with index ≡ i (mod n).
pub fn shard_indices(count: u64, shard: (u64, u64)) -> impl Iterator<Item = u64> {
    (shard.0..count).step_by(shard.1.max(1) as usize)
}

/// The trial duration of trial `index`, whole seconds: uniform in the
/// bounds, from its seed (dynamaestro draws an integer too).
pub fn trial_duration(conf: &TrialConf, seed: u64, index: u64) -> u64 {
    let mut rng = Rng::new(
        seed.wrapping_add(index).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03,
    );
    let [lo, hi] = conf.duration_bounds;
    lo + rng.next_u64() % (hi - lo + 1)
}

/// The date and time in UTC as fmrbenchmark's trial runner writes it
/// (`%Y-%m-%d %H:%M:%S`), from the system clock.
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_follow_the_challenge_rules() {
        assert_eq!(score(false, false, 2, 2, 0.1), 0.0);
        assert_eq!(score(true, false, 2, 2, 0.1), -1.0);
        assert!((score(true, true, 3, 2, 0.5) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn shards_partition_the_trials() {
        let mut all: Vec<u64> = (0..3).flat_map(|i| shard_indices(10, (i, 3))).collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
    }
}
