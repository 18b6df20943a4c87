//! The benchmark's trial record in dynamaestro's layout, and chainsynth's run
//! report built on it: one typed struct per file, read and written by serde.
//! `report` and `trials` write them; `verify` reads them.
//!
//! dynamaestro's layout (fmrbenchmark `dynamaestro/src/main.cpp`,
//! `tgt_scribe`): `duration` in whole seconds, `start_time` and
//! `decision_time` as integer `[sec, nsec]` pairs on one clock, and
//! trajectory rows `[sec, nsec, u_1..u_d, x_1..x_(d r)]` in which each row's
//! state is the one reached by applying that row's input for one period to
//! the previous row's state. Xinit is not a row: it is in the instance. A
//! trial declared unrealizable has no `trajectory` key.

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeSeq;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use crate::control::Model;
use crate::product::Verdict;

/// A time on the trial clock, `[sec, nsec]` with integer parts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Stamp(pub u64, pub u32);

impl Stamp {
    /// The stamp `nanos` nanoseconds after the clock's origin.
    pub fn from_nanos(nanos: u64) -> Stamp {
        Stamp(nanos / 1_000_000_000, (nanos % 1_000_000_000) as u32)
    }

    /// Nanoseconds since the clock's origin (`None` when nsec is not below 1e9
    /// or the total overflows).
    pub fn nanos(self) -> Option<u64> {
        (self.1 < 1_000_000_000)
            .then(|| {
                self.0
                    .checked_mul(1_000_000_000)?
                    .checked_add(u64::from(self.1))
            })
            .flatten()
    }

    /// The system clock now (nanoseconds since the Unix epoch).
    pub fn now() -> Stamp {
        let since = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Stamp(since.as_secs(), since.subsec_nanos())
    }

    /// This stamp plus `seconds` (rounded to the nanosecond, saturating).
    pub fn after(self, seconds: f64) -> Stamp {
        let base = self.nanos().unwrap_or(u64::MAX);
        let add = (seconds.max(0.0) * 1e9).round();
        let add = if add >= u64::MAX as f64 {
            u64::MAX
        } else {
            add as u64
        };
        Stamp::from_nanos(base.saturating_add(add))
    }
}

/// One trajectory row: its stamp, then the input and the state reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// When the state was reached.
    pub stamp: Stamp,
    /// `u_1..u_d` then `x_1..x_(d r)`.
    pub values: Vec<f64>,
}

impl Serialize for Row {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(2 + self.values.len()))?;
        seq.serialize_element(&self.stamp.0)?;
        seq.serialize_element(&self.stamp.1)?;
        for v in &self.values {
            if !v.is_finite() {
                return Err(serde::ser::Error::custom(
                    "a trajectory row holds a non-finite number",
                ));
            }
            seq.serialize_element(v)?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for Row {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Row, D::Error> {
        struct RowVisitor;
        impl<'de> Visitor<'de> for RowVisitor {
            type Value = Row;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a row [sec, nsec, u.., x..] with integer sec and nsec")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Row, A::Error> {
                let sec: u64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let nsec: u32 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if nsec >= 1_000_000_000 {
                    return Err(de::Error::custom(format!(
                        "nsec {nsec} is not below 1000000000"
                    )));
                }
                let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(Row {
                    stamp: Stamp(sec, nsec),
                    values,
                })
            }
        }
        deserializer.deserialize_seq(RowVisitor)
    }
}

/// One trial as dynamaestro writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// The trial's nominal (hidden) duration, whole seconds.
    pub duration: u64,
    /// When the instance was issued.
    pub start_time: Stamp,
    /// The instance, version-0 JSON.
    pub problem_instance: Value,
    /// When the first input was issued (absent if the controller never answered).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decision_time: Option<Stamp>,
    /// The controller's declaration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realizable: Option<bool>,
    /// The rows (absent for a trial declared unrealizable).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Vec<Row>>,
}

impl TrialRecord {
    /// Seconds from the instance to the first input, as tdstat.py computes it.
    pub fn decision_seconds(&self) -> Option<f64> {
        let start = self.start_time.nanos()?;
        let decided = self.decision_time?.nanos()?;
        Some(decided.checked_sub(start)? as f64 * 1e-9)
    }
}

/// The rows of a run that starts at `decision`: row k holds `inputs[k]` and
/// `states[k + 1]`, stamped `decision + (k + 1) dt`.
///
/// # Arguments
/// * `states`: samples from the initial state on (`states[0]` is Xinit).
/// * `inputs`: `inputs[k]` is applied from sample k to k + 1.
pub fn rows(states: &[Vec<f64>], inputs: &[Vec<f64>], dt: f64, decision: Stamp) -> Vec<Row> {
    (1..states.len())
        .map(|k| {
            let mut values = inputs[k - 1].clone();
            values.extend_from_slice(&states[k]);
            Row {
                stamp: decision.after(k as f64 * dt),
                values,
            }
        })
        .collect()
}

/// States (from Xinit on) and inputs (`inputs[k]` applied from sample k to
/// k + 1; the last, applied after the data ends, is 0), one per sample.
pub type Samples = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// The samples of a trajectory of a problem of dimension d that starts at
/// `init`: the inverse of [`rows`].
///
/// A trajectory row that does not fit the problem.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("trajectory row {row} {what}")]
pub struct RowError {
    /// The row's index.
    pub row: usize,
    /// What is wrong with it.
    pub what: String,
}

/// # Errors
/// A row whose length is not `d + init.len()` or that holds a non-finite number.
pub fn samples(rows: &[Row], init: &[f64], d: usize) -> Result<Samples, RowError> {
    let width = d + init.len();
    let mut states = Vec::with_capacity(rows.len() + 1);
    let mut inputs = Vec::with_capacity(rows.len() + 1);
    states.push(init.to_vec());
    for (k, row) in rows.iter().enumerate() {
        if row.values.len() != width {
            return Err(RowError {
                row: k,
                what: format!(
                    "has {} entries; expected {} (sec, nsec, {d} inputs, {} states)",
                    row.values.len() + 2,
                    width + 2,
                    init.len()
                ),
            });
        }
        if row.values.iter().any(|v| !v.is_finite()) {
            return Err(RowError {
                row: k,
                what: "holds a non-finite number".into(),
            });
        }
        inputs.push(row.values[..d].to_vec());
        states.push(row.values[d..].to_vec());
    }
    inputs.push(vec![0.0; d]);
    Ok((states, inputs))
}

/// The version of the run report format.
pub const RUN_REPORT_VERSION: u64 = 0;

/// The run report of `synth -o`: a trial record plus chainsynth's fields.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunReport {
    /// The format's version ([`RUN_REPORT_VERSION`]).
    pub version: u64,
    /// The benchmark's fields.
    #[serde(flatten)]
    pub record: TrialRecord,
    /// chainsynth's fields.
    pub chainsynth: RunFields,
}

/// chainsynth's fields of a run report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunFields {
    /// The answer.
    pub verdict: Verdict,
    /// The one-sentence reason.
    pub reason: String,
    /// The formula the run is for (canonical print).
    pub formula: String,
    /// Stepping model of the rows.
    pub model: Model,
    /// Sample period.
    pub dt: f64,
    /// Rows at the start in which the chain was held at rest while the plan was made.
    #[serde(default)]
    pub hold_steps: usize,
    /// Sample indices (0 is Xinit, k is row k - 1) at which the repeated
    /// cycles begin. The rows before the first are the run's stem: the hold,
    /// the prefix and, when the cycle was searched again on its own, its
    /// first pass.
    #[serde(default)]
    pub cycle_starts: Option<Vec<usize>>,
    /// Why a realizable answer produced no verified run, if it did not.
    #[serde(default)]
    pub failure: Option<String>,
    /// Everything else (timings, sizes, witness, polyline, gain, verification).
    #[serde(flatten)]
    pub details: serde_json::Map<String, Value>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_integer_pairs_then_numbers() {
        let row = Row {
            stamp: Stamp(3, 5),
            values: vec![0.5, -1.0],
        };
        let text = serde_json::to_string(&row).unwrap();
        assert_eq!(text, "[3,5,0.5,-1.0]");
        assert_eq!(serde_json::from_str::<Row>(&text).unwrap(), row);
        assert!(serde_json::from_str::<Row>("[0.0, 0, 1]").is_err());
        assert!(serde_json::from_str::<Row>("[0, 1000000000, 1]").is_err());
        assert!(serde_json::from_str::<Row>("[0]").is_err());
    }

    #[test]
    fn non_finite_numbers_are_refused_not_written_as_null() {
        let row = Row {
            stamp: Stamp(0, 0),
            values: vec![f64::NAN],
        };
        assert!(serde_json::to_string(&row).is_err());
    }

    #[test]
    fn rows_pair_each_input_with_the_state_it_reaches() {
        let states = vec![vec![0.0], vec![1.0], vec![3.0]];
        let inputs = vec![vec![10.0], vec![20.0], vec![0.0]];
        let r = rows(&states, &inputs, 0.5, Stamp(7, 0));
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].values, vec![10.0, 1.0]);
        assert_eq!(r[1].values, vec![20.0, 3.0]);
        assert_eq!(r[0].stamp, Stamp(7, 500_000_000));
        assert_eq!(r[1].stamp, Stamp(8, 0));
    }

    #[test]
    fn an_unrealizable_record_has_no_trajectory_key() {
        let record = TrialRecord {
            duration: 30,
            start_time: Stamp(1, 2),
            problem_instance: Value::Null,
            decision_time: Some(Stamp(1, 3)),
            realizable: Some(false),
            trajectory: None,
        };
        let v: Value = serde_json::to_value(&record).unwrap();
        assert!(v.get("trajectory").is_none());
        assert_eq!(v["start_time"], serde_json::json!([1, 2]));
        assert!((record.decision_seconds().unwrap() - 1e-9).abs() < 1e-15);
    }
}
