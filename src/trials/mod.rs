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
use serde_json::Value;

use crate::product::Realizability;
use crate::sim::SimOptions;
use crate::spec::{self, Problem};
use crate::synth::{synthesize, SynthOptions};
use crate::verify::{verify_trajectory, Stepping};

/// A trial configuration in the benchmark's JSON form. Bounds are inclusive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConf {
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
    /// Trial duration range, seconds.
    #[serde(default = "default_duration")]
    pub duration_bounds: [f64; 2],
    /// Number of trials.
    #[serde(default = "default_trials")]
    pub number_trials: usize,
}

fn default_duration() -> [f64; 2] {
    [30.0, 60.0]
}

fn default_trials() -> usize {
    1
}

impl TrialConf {
    /// Checks the bounds: ordered, positive where they must be, finite.
    pub fn validate(&self) -> Result<(), String> {
        let ordered = |name: &str, b: [usize; 2], min: usize| {
            if b[0] > b[1] {
                Err(format!(
                    "{name}: the lower bound {} exceeds the upper bound {}",
                    b[0], b[1]
                ))
            } else if b[0] < min {
                Err(format!("{name}: must be at least {min}"))
            } else {
                Ok(())
            }
        };
        ordered("output_dim_bounds", self.output_dim_bounds, 1)?;
        ordered(
            "number_integrators_bounds",
            self.number_integrators_bounds,
            1,
        )?;
        ordered("number_goals_bounds", self.number_goals_bounds, 1)?;
        ordered("number_obstacles_bounds", self.number_obstacles_bounds, 0)?;
        if self.output_dim_bounds[1] > 64 || self.number_integrators_bounds[1] > 64 {
            return Err("output dimension and integrators are limited to 64".into());
        }
        if self.number_goals_bounds[1] > 10_000 || self.number_obstacles_bounds[1] > 10_000 {
            return Err("goal and obstacle counts are limited to 10000".into());
        }
        for (name, b) in [
            ("period_bounds", self.period_bounds),
            ("duration_bounds", self.duration_bounds),
        ] {
            if !(b[0].is_finite() && b[1].is_finite() && 0.0 < b[0] && b[0] <= b[1]) {
                return Err(format!("{name}: need 0 < lower <= upper, both finite"));
            }
        }
        if self.duration_bounds[1] / self.period_bounds[0] > 1e7 {
            return Err("duration / period exceeds 1e7 steps per trial".into());
        }
        for (name, v) in [("Y", &self.y), ("U", &self.u)] {
            if v.is_empty() || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(format!(
                    "{name}: need one or more positive finite half-widths"
                ));
            }
        }
        Ok(())
    }

    /// The half-width of Y (or U) on axis j: the last entry repeats.
    pub fn half_width(v: &[f64], j: usize) -> f64 {
        v[j.min(v.len() - 1)]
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

/// The benchmark's score of a trial: 0 when declared unrealizable (skipped),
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

/// One trial in the benchmark's data layout (plus its index, for merging shards).
#[derive(Serialize, Deserialize)]
pub struct TrialRecord {
    /// Trial index in the campaign.
    pub index: usize,
    /// Seconds the trial ran.
    pub duration: f64,
    /// Start time of the trial (seconds; trials run in simulated time from 0).
    pub start_time: f64,
    /// The instance, version-0 JSON.
    pub problem_instance: Value,
    /// Seconds from the instance to the first input.
    pub decision_time: f64,
    /// Declared realizable.
    pub realizable: bool,
    /// Rows `[sec, nsec, u_1..u_d, x_1..x_(d r)]`.
    pub trajectory: Vec<Vec<f64>>,
}

/// A trial's record in the benchmark's data layout, and its summary.
pub struct TrialResult {
    /// The record, serialized.
    pub record: String,
    /// The summary row.
    pub summary: TrialSummary,
}

/// Runs one trial of `problem` for `duration` seconds with `controller`.
pub fn run_trial(
    index: usize,
    problem: &Problem,
    duration: f64,
    controller: Controller,
) -> TrialResult {
    let dt = problem.period.unwrap_or(crate::synth::DEFAULT_PERIOD);
    let (realizable, decision_time, states, inputs) = match controller {
        Controller::Chainsynth => {
            let options = SynthOptions {
                sim: SimOptions {
                    duration: Some(duration),
                    ..SimOptions::default()
                },
                ..SynthOptions::default()
            };
            let run = synthesize(problem, &options);
            let realizable =
                matches!(run.verdict, Realizability::Realizable(_)) && run.trajectory.is_some();
            let (states, inputs) = run
                .trajectory
                .map(|t| (t.states, t.inputs))
                .unwrap_or_default();
            (realizable, run.timings.decision_seconds(), states, inputs)
        }
        Controller::ReferenceLqr => {
            let started = Instant::now();
            let controller = reference_lqr(problem, dt);
            let decision_time = started.elapsed().as_secs_f64();
            let (states, inputs) = controller
                .map(|c| c.simulate(problem, duration))
                .unwrap_or_default();
            (true, decision_time, states, inputs)
        }
    };
    let check = (!states.is_empty())
        .then(|| verify_trajectory(problem, &states, &inputs, dt, Stepping::Euler, &[]));
    let goals = problem
        .regions
        .iter()
        .filter(|g| problem.formula.atoms().contains(&g.name))
        .count();
    // Declared realizable, safe, and every goal visited at least once in the trial.
    let satisfied = realizable
        && check.as_ref().is_some_and(|c| {
            c.violations.is_empty() && (goals == 0 || !c.all_visited_at.is_empty())
        });
    let cycle_time = check.and_then(|c| c.cycle_time);
    let d = problem.dims;
    let rows: Vec<Vec<f64>> = states
        .iter()
        .zip(&inputs)
        .enumerate()
        .map(|(k, (x, u))| {
            let t = k as f64 * dt;
            let mut row = vec![
                t.floor(),
                ((t - t.floor()) * 1e9).round().min(999_999_999.0),
            ];
            row.extend_from_slice(u);
            row.extend_from_slice(x);
            row
        })
        .collect();
    let instance: Value = serde_json::from_str(&spec::to_json(problem)).unwrap_or(Value::Null);
    let record = serde_json::to_string(&TrialRecord {
        index,
        duration,
        start_time: 0.0,
        problem_instance: instance,
        decision_time,
        realizable,
        trajectory: rows,
    })
    .expect("finite numbers serialize");
    let summary = TrialSummary {
        index,
        realizable,
        satisfied,
        dims: d,
        order: problem.order,
        goals: problem.regions.len(),
        obstacles: problem.obstacles.len(),
        decision_time,
        cycle_time,
        score: score(realizable, satisfied, d, problem.order, decision_time),
    };
    TrialResult { record, summary }
}

/// Which trials of `count` belong to shard `i` of `n`: those with index ≡ i (mod n).
pub fn shard_indices(count: usize, shard: (usize, usize)) -> Vec<usize> {
    (0..count).filter(|k| k % shard.1 == shard.0).collect()
}

/// The trial duration of trial `index`: uniform in the bounds, from its seed.
pub fn trial_duration(conf: &TrialConf, seed: u64, index: usize) -> f64 {
    let mut rng = Rng::new(
        seed.wrapping_add(index as u64)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ 0xD1B5_4A32_D192_ED03,
    );
    rng.uniform(conf.duration_bounds[0], conf.duration_bounds[1])
}

/// Today's date and time in UTC, ISO 8601, from the system clock.
pub fn now_iso8601() -> String {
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
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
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
        let mut all: Vec<usize> = (0..3).flat_map(|i| shard_indices(10, (i, 3))).collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
    }
}
