//! A campaign: trials spread over threads (rayon), a progress bar on a
//! terminal, data files in the benchmark's layout, summaries, shard merging.

use std::io::Write;

use rayon::prelude::*;
use serde_json::Value;

use super::{
    generate, now_utc, run_trial, shard_indices, trial_duration, Controller, TrialConf,
    TrialResult, TrialSummary,
};
use crate::spec::Problem;

/// What a campaign runs.
pub struct Campaign {
    /// The trial configuration.
    pub conf: TrialConf,
    /// The configuration as given (the data file's `trialconf`).
    pub conf_as_given: Value,
    /// The campaign's seed.
    pub seed: u64,
    /// Instances to run instead of generated ones (trial k runs instance k mod n).
    pub problems: Option<Vec<Problem>>,
    /// This shard: (index, count).
    pub shard: (u64, u64),
    /// Worker threads.
    pub jobs: usize,
    /// Seconds each trial's decision may take (at most the trial's duration).
    pub timeout: Option<f64>,
}

/// Trials run at once between writes: bounds the memory a campaign holds.
const TRIALS_PER_BATCH: usize = 64;

impl Campaign {
    fn problem(&self, index: u64) -> Problem {
        match &self.problems {
            Some(list) => list[(index % list.len() as u64) as usize].clone(),
            None => generate(&self.conf, self.seed, index as usize),
        }
    }

    /// How many trials this shard runs.
    pub fn shard_len(&self) -> u64 {
        shard_indices(self.conf.number_trials, self.shard).count() as u64
    }

    /// Runs this shard's trials with `controller` and streams the data file
    /// (`{"version": 0, "date", "trialconf", ..., "trials": [...]}`) to `out`
    /// in trial order, a batch at a time; `done` is called as each trial ends.
    ///
    /// # Errors
    /// The thread pool cannot start, or writing fails.
    pub fn run(
        &self,
        controller: Controller,
        out: &mut impl Write,
        done: &(dyn Fn() + Sync),
    ) -> Result<Vec<TrialSummary>, String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs)
            .build()
            .map_err(|e| e.to_string())?;
        let write_error = |e: std::io::Error| format!("cannot write the data file: {e}");
        writeln!(
            out,
            "{{\"version\": 0, \"date\": {}, \"trialconf\": {}, \"controller\": {}, \"seed\": {}, \"shard\": [{}, {}], \"trials\": [",
            json(&now_utc()),
            json(&self.conf_as_given),
            json(&controller.name()),
            self.seed,
            self.shard.0,
            self.shard.1
        )
        .map_err(write_error)?;
        let mut summaries = Vec::new();
        let mut indices = shard_indices(self.conf.number_trials, self.shard);
        loop {
            let batch: Vec<u64> = indices.by_ref().take(TRIALS_PER_BATCH).collect();
            if batch.is_empty() {
                break;
            }
            let results: Vec<TrialResult> = pool.install(|| {
                batch
                    .par_iter()
                    .map(|&k| {
                        let duration = trial_duration(&self.conf, self.seed, k);
                        let result =
                            run_trial(k, &self.problem(k), duration, controller, self.timeout);
                        done();
                        result
                    })
                    .collect()
            });
            for r in results {
                if !summaries.is_empty() {
                    out.write_all(b",\n").map_err(write_error)?;
                }
                serde_json::to_writer(&mut *out, &r.entry).map_err(|e| e.to_string())?;
                summaries.push(r.summary);
            }
        }
        out.write_all(b"\n]}\n").map_err(write_error)?;
        Ok(summaries)
    }
}

/// The JSON text of a value without floats (it always serializes).
fn json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).expect("strings and JSON values serialize")
}

/// The analysis table: one row per trial, then the total score.
pub fn summary_table(controller: &str, rows: &[TrialSummary]) -> String {
    let mut out = format!(
        "{controller}\n{:>5} {:>10} {:>9} {:>4} {:>4} {:>5} {:>9} {:>12} {:>19} {:>12}\n",
        "trial",
        "realizable",
        "satisfied",
        "dims",
        "ints",
        "goals",
        "obstacles",
        "decision-s",
        "cycle-min/max-s",
        "score"
    );
    for r in rows {
        let cycle = r
            .cycle_time
            .map_or("-".to_string(), |(lo, hi)| format!("{lo:.2}/{hi:.2}"));
        // A trial left undecided within its time has no decision time.
        let decision = if r.decision_time.is_finite() {
            format!("{:.6}", r.decision_time)
        } else {
            "-".to_string()
        };
        out.push_str(&format!(
            "{:>5} {:>10} {:>9} {:>4} {:>4} {:>5} {:>9} {:>12} {:>19} {:>12.2}\n",
            r.index,
            r.realizable,
            r.satisfied,
            r.dims,
            r.order,
            r.goals,
            r.obstacles,
            decision,
            cycle,
            r.score
        ));
    }
    let total: f64 = rows.iter().map(|r| r.score).sum();
    let failed = rows.iter().filter(|r| r.score < 0.0).count();
    let undecided = rows.iter().filter(|r| !r.decision_time.is_finite()).count();
    let skipped = rows
        .iter()
        .filter(|r| !r.realizable)
        .count()
        .saturating_sub(undecided);
    out.push_str(&format!("{controller}: {} trials, {skipped} declared unrealizable, {undecided} undecided, {failed} failed, total score {total:.2}\n", rows.len()));
    out
}

/// Joins shard data files (name, text) of one campaign: the same
/// configuration, controller and seed, trials sorted by index, none twice,
/// and, unless `allow_partial`, every trial of the configuration present.
///
/// # Errors
/// A file that is not a data file, files of different campaigns, a trial in
/// two shards, or missing trials (named by index).
pub fn merge(files: &[(String, String)], allow_partial: bool) -> Result<String, String> {
    let mut campaign: Option<(Value, Value, Value)> = None;
    let mut trials: Vec<Value> = Vec::new();
    for (name, text) in files {
        let v: Value = serde_json::from_str(text)
            .map_err(|e| format!("{name}:{}:{}: invalid JSON: {e}", e.line(), e.column()))?;
        if v.get("version").and_then(Value::as_u64) != Some(0) {
            return Err(format!("{name}: not a version-0 trial data file"));
        }
        let key = |k: &str| v.get(k).cloned().unwrap_or(Value::Null);
        let this = (key("trialconf"), key("controller"), key("seed"));
        match &campaign {
            Some(c) if *c != this => {
                return Err(format!(
                    "{name}: a different campaign (trial configuration, controller or seed differs)"
                ))
            }
            None => campaign = Some(this),
            _ => {}
        }
        let list = v
            .get("trials")
            .and_then(Value::as_array)
            .ok_or_else(|| format!("{name}: no trials array"))?;
        trials.extend(list.iter().cloned());
    }
    let (conf, controller, seed) = campaign.ok_or("no shard to merge")?;
    let index = |t: &Value| t.get("index").and_then(Value::as_u64);
    if trials.iter().any(|t| index(t).is_none()) {
        return Err("a trial lacks its index".into());
    }
    trials.sort_by_key(|t| index(t));
    if let Some(w) = trials.windows(2).find(|w| index(&w[0]) == index(&w[1])) {
        return Err(format!(
            "trial {} appears in two shards",
            index(&w[0]).unwrap_or(0)
        ));
    }
    let expected = conf
        .get("number_trials")
        .and_then(Value::as_u64)
        .unwrap_or(1);
    let present: std::collections::BTreeSet<u64> = trials.iter().filter_map(index).collect();
    let missing: Vec<u64> = (0..expected).filter(|k| !present.contains(k)).collect();
    if !missing.is_empty() && !allow_partial {
        let shown: Vec<String> = missing.iter().take(20).map(u64::to_string).collect();
        return Err(format!(
            "{} of {expected} trials are missing (indices {}{}); merge every shard, or pass --allow-partial",
            missing.len(),
            shown.join(", "),
            if missing.len() > 20 { ", ..." } else { "" }
        ));
    }
    let body: Vec<String> = trials.iter().map(Value::to_string).collect();
    Ok(format!(
        "{{\"version\": 0, \"date\": {}, \"trialconf\": {conf}, \"controller\": {controller}, \"seed\": {seed}, \"trials\": [\n{}\n]}}\n",
        Value::from(now_utc()),
        body.join(",\n")
    ))
}
