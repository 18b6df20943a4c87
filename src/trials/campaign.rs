//! A campaign: trials spread over threads (rayon), a progress bar on a
//! terminal, data files in the benchmark's layout, summaries, shard merging.

use rayon::prelude::*;
use serde_json::Value;

use super::{
    generate, now_iso8601, run_trial, shard_indices, trial_duration, Controller, TrialConf,
    TrialResult, TrialSummary,
};
use crate::spec::Problem;

/// What a campaign runs.
pub struct Campaign {
    /// The trial configuration.
    pub conf: TrialConf,
    /// The campaign's seed.
    pub seed: u64,
    /// Instances to run instead of generated ones (trial k runs instance k mod n).
    pub problems: Option<Vec<Problem>>,
    /// This shard: (index, count).
    pub shard: (usize, usize),
    /// Worker threads.
    pub jobs: usize,
}

impl Campaign {
    fn problem(&self, index: usize) -> Problem {
        match &self.problems {
            Some(list) => list[index % list.len()].clone(),
            None => generate(&self.conf, self.seed, index),
        }
    }

    /// Runs this shard's trials with `controller`, in trial order.
    pub fn run(&self, controller: Controller) -> Result<Vec<TrialResult>, String> {
        let indices = shard_indices(self.conf.number_trials, self.shard);
        let bar = indicatif::ProgressBar::new(indices.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} trials, {eta} left",
            )
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
        );
        bar.set_prefix(controller.name());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs)
            .build()
            .map_err(|e| e.to_string())?;
        let results = pool.install(|| {
            indices
                .par_iter()
                .map(|&k| {
                    let duration = trial_duration(&self.conf, self.seed, k);
                    let result = run_trial(k, &self.problem(k), duration, controller);
                    bar.inc(1);
                    result
                })
                .collect::<Vec<_>>()
        });
        bar.finish_and_clear();
        Ok(results)
    }

    /// The data file: `{"version": 0, "date", "trialconf", "trials": [...]}`.
    pub fn data_file(&self, results: &[TrialResult]) -> String {
        let conf = serde_json::to_string(&self.conf).expect("a configuration serializes");
        let trials: Vec<&str> = results.iter().map(|r| r.record.as_str()).collect();
        format!(
            "{{\"version\": 0, \"date\": \"{}\", \"trialconf\": {conf}, \"shard\": [{}, {}], \"seed\": {}, \"trials\": [\n{}\n]}}\n",
            now_iso8601(),
            self.shard.0,
            self.shard.1,
            self.seed,
            trials.join(",\n")
        )
    }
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
        out.push_str(&format!(
            "{:>5} {:>10} {:>9} {:>4} {:>4} {:>5} {:>9} {:>12.6} {:>19} {:>12.2}\n",
            r.index,
            r.realizable,
            r.satisfied,
            r.dims,
            r.order,
            r.goals,
            r.obstacles,
            r.decision_time,
            cycle,
            r.score
        ));
    }
    let total: f64 = rows.iter().map(|r| r.score).sum();
    let failed = rows.iter().filter(|r| r.score < 0.0).count();
    let skipped = rows.iter().filter(|r| !r.realizable).count();
    out.push_str(&format!("{controller}: {} trials, {skipped} declared unrealizable, {failed} failed, total score {total:.2}\n", rows.len()));
    out
}

/// Joins shard data files (name, text) of one campaign: the same
/// configuration and seed, trials sorted by index, none twice.
pub fn merge(files: &[(String, String)]) -> Result<String, String> {
    let mut conf: Option<Value> = None;
    let mut seed: Option<Value> = None;
    let mut trials: Vec<Value> = Vec::new();
    for (name, text) in files {
        let v: Value = serde_json::from_str(text)
            .map_err(|e| format!("{name}:{}:{}: invalid JSON: {e}", e.line(), e.column()))?;
        if v.get("version").and_then(Value::as_u64) != Some(0) {
            return Err(format!("{name}: not a version-0 trial data file"));
        }
        let this_conf = v
            .get("trialconf")
            .cloned()
            .ok_or_else(|| format!("{name}: no trialconf"))?;
        let this_seed = v.get("seed").cloned().unwrap_or(Value::Null);
        match (&conf, &seed) {
            (Some(c), Some(s)) if *c != this_conf || *s != this_seed => {
                return Err(format!(
                    "{name}: a different campaign (trial configuration or seed differs)"
                ))
            }
            (None, _) => {
                conf = Some(this_conf);
                seed = Some(this_seed);
            }
            _ => {}
        }
        let list = v
            .get("trials")
            .and_then(Value::as_array)
            .ok_or_else(|| format!("{name}: no trials array"))?;
        trials.extend(list.iter().cloned());
    }
    let index = |t: &Value| t.get("index").and_then(Value::as_u64);
    if trials.iter().any(|t| index(t).is_none()) {
        return Err("a trial lacks its index".into());
    }
    trials.sort_by_key(|t| index(t));
    if trials.windows(2).any(|w| index(&w[0]) == index(&w[1])) {
        return Err("a trial appears in two shards".into());
    }
    let body: Vec<String> = trials.iter().map(Value::to_string).collect();
    Ok(format!(
        "{{\"version\": 0, \"date\": \"{}\", \"trialconf\": {}, \"seed\": {}, \"trials\": [\n{}\n]}}\n",
        now_iso8601(),
        conf.unwrap_or(Value::Null),
        seed.unwrap_or(Value::Null),
        body.join(",\n")
    ))
}
