//! Campaigns: data files load back and their trajectories verify; scores
//! follow the challenge's arithmetic for both controllers on hand-checked
//! instances; seeded runs are reproducible; shards merge into the whole.

mod common;
use common::chainsynth;

use std::path::{Path, PathBuf};

use chainsynth::spec;
use chainsynth::trials::{run_trial, Controller, TrialEntry};
use chainsynth::verify::{verify_trajectory, Stepping};

fn temp(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("chainsynth-campaign-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const CONF: &str = r#"{"output_dim_bounds": [1, 3], "number_integrators_bounds": [1, 3], "number_goals_bounds": [1, 4], "number_obstacles_bounds": [0, 2], "period_bounds": [0.01, 0.05], "Y": [10], "U": [1], "duration_bounds": [30, 60], "number_trials": 12}"#;

fn load(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every field of a trial has dynamaestro's type: `duration` an integer,
/// `start_time` and `decision_time` integer pairs, rows integer pairs then
/// numbers; no `trajectory` key unless declared realizable.
fn assert_dynamaestro_types(t: &serde_json::Value) {
    assert!(t["duration"].is_u64(), "{}", t["duration"]);
    let pair = |v: &serde_json::Value| {
        let a = v.as_array().unwrap();
        a.len() == 2 && a[0].is_u64() && a[1].as_u64().is_some_and(|n| n < 1_000_000_000)
    };
    assert!(pair(&t["start_time"]));
    if t.get("decision_time").is_some() {
        assert!(pair(&t["decision_time"]));
        assert!(t["realizable"].is_boolean());
    }
    match t.get("trajectory") {
        Some(rows) => {
            assert_eq!(t["realizable"], true);
            for row in rows.as_array().unwrap() {
                let row = row.as_array().unwrap();
                assert!(row[0].is_u64() && row[1].is_u64());
                assert!(row[2..].iter().all(|v| v.is_f64() || v.is_i64()));
            }
        }
        None => assert_ne!(t["realizable"], true),
    }
}

/// Replays the rows as the benchmark pairs them, written here apart from the
/// library: from Xinit, each row's state is forward Euler of the previous
/// state under that row's input for one period. Returns the largest error.
fn replay_error(p: &spec::Problem, rows: &[serde_json::Value]) -> f64 {
    let (d, r) = (p.dims, p.order);
    let dt = p.period.unwrap();
    let mut x = p.init.clone();
    let mut worst: f64 = 0.0;
    for row in rows {
        let row: Vec<f64> = row.as_array().unwrap()[2..]
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let (u, state) = row.split_at(d);
        let mut next = x.clone();
        for j in 0..d {
            for i in 0..r - 1 {
                next[i * d + j] = x[i * d + j] + dt * x[(i + 1) * d + j];
            }
            next[(r - 1) * d + j] = x[(r - 1) * d + j] + dt * u[j];
        }
        for (a, b) in next.iter().zip(state) {
            worst = worst.max((a - b).abs() / (1.0 + a.abs()));
        }
        x = state.to_vec();
    }
    worst
}

#[test]
fn data_files_have_dynamaestros_layout_and_pairing() {
    let dir = temp("verify");
    let conf = dir.join("conf.json");
    std::fs::write(&conf, CONF).unwrap();
    let data = dir.join("data.json");
    let o = chainsynth(&[
        "trials",
        conf.to_str().unwrap(),
        "-o",
        data.to_str().unwrap(),
        "--jobs",
        "2",
        "--compare",
        "reference-lqr",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for file in [data.clone(), dir.join("data.reference-lqr.json")] {
        let v = load(&file);
        assert_eq!(v["version"], 0);
        assert_eq!(v["trialconf"], load(&conf), "the configuration as given");
        assert_eq!(
            v["date"].as_str().unwrap().len(),
            "2016-05-16 12:00:00".len()
        );
        let trials = v["trials"].as_array().unwrap();
        assert_eq!(trials.len(), 12);
        for t in trials {
            assert_dynamaestro_types(t);
            let Some(rows) = t.get("trajectory") else {
                continue;
            };
            let p = spec::from_json("instance", &t["problem_instance"].to_string()).unwrap();
            let rows = rows.as_array().unwrap();
            assert!(
                replay_error(&p, rows) <= 1e-9,
                "{file:?} trial {}",
                t["index"]
            );
            let record: TrialEntry = serde_json::from_value(t.clone()).unwrap();
            let rows = record.record.trajectory.unwrap();
            let (states, inputs) = chainsynth::record::samples(&rows, &p.init, p.dims).unwrap();
            let check = verify_trajectory(
                &p,
                &states,
                &inputs,
                p.period.unwrap(),
                Stepping::Euler,
                &[],
            );
            if file == data {
                assert!(
                    check.violations.is_empty(),
                    "trial {}: {:?}",
                    record.index,
                    check.violations.first()
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_benchmarks_own_configuration_runs() {
    let conf = common::data().join("trialconf/mc-small-out3-order3.json");
    let dir = temp("real-conf");
    let data = dir.join("data.json");
    let o = chainsynth(&[
        "trials",
        conf.to_str().unwrap(),
        "-o",
        data.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = load(&data);
    assert_eq!(v["trialconf"]["problem_domain"], "integrator_chains");
    let trials = v["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 5);
    for t in trials {
        assert_dynamaestro_types(t);
        assert!((30..=60).contains(&t["duration"].as_u64().unwrap()));
    }
    // Another version or domain is a located error.
    let text = std::fs::read_to_string(&conf).unwrap();
    for (from, to, key) in [
        ("\"version\": 0", "\"version\": 1", "version"),
        ("\"integrator_chains\"", "\"scaling\"", "problem_domain"),
        ("\"Y\": [10]", "\"Y\": [1e308]", "Y"),
    ] {
        let bad = dir.join("bad.json");
        std::fs::write(&bad, text.replace(from, to)).unwrap();
        let o = chainsynth(&[
            "trials",
            bad.to_str().unwrap(),
            "-o",
            data.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        let line = text.lines().position(|l| l.contains(from)).unwrap() + 1;
        assert!(
            stderr.contains(&format!("bad.json:{line}:")),
            "{key}: {stderr}"
        );
        assert!(stderr.contains(key), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scores_follow_the_arithmetic_on_hand_checked_instances() {
    let parse = |s: &str| spec::parse("hand", s).unwrap();
    // Start inside an obstacle: chainsynth declares it unrealizable (score 0);
    // the reference controller declares it realizable and collides (-1).
    let trapped = parse("system { dims 2 order 2 input box [-1, 1]^2 period 0.05 } workspace box [-10, 10]^2
        region goal_0 = box [5, 6]^2 obstacle obstacle_0 = box [-1, 1]^2 init [0, 0] spec G !obstacle_0 & G F goal_0");
    let ours = run_trial(0, &trapped, 30, Controller::Chainsynth, None);
    assert_eq!((ours.summary.realizable, ours.summary.score), (false, 0.0));
    let theirs = run_trial(0, &trapped, 30, Controller::ReferenceLqr, None);
    assert_eq!(
        (
            theirs.summary.realizable,
            theirs.summary.satisfied,
            theirs.summary.score
        ),
        (true, false, -1.0)
    );
    // One nearby goal in open space: both succeed; score = d * r / decision time.
    let open = parse(
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 } workspace box [-10, 10]^2
        region goal_0 = box [1, 2]^2 init [0, 0] spec G F goal_0",
    );
    for c in [Controller::Chainsynth, Controller::ReferenceLqr] {
        let r = run_trial(0, &open, 30, c, None);
        assert!(r.summary.satisfied, "{c:?}");
        let expected = 4.0 / r.summary.decision_time;
        assert!(
            (r.summary.score - expected).abs() <= 1e-9 * expected,
            "{c:?}"
        );
    }
    // A goal behind a wall on the line: chainsynth declares it unrealizable;
    // the reference controller drives into the wall.
    let walled = parse(
        "system { dims 1 order 1 input box [-1, 1] period 0.05 } workspace box [-10, 10]
        region goal_0 = box [5, 6] obstacle wall = box [2, 3] init [0] spec G F goal_0",
    );
    assert_eq!(
        run_trial(0, &walled, 30, Controller::Chainsynth, None)
            .summary
            .score,
        0.0
    );
    assert_eq!(
        run_trial(0, &walled, 30, Controller::ReferenceLqr, None)
            .summary
            .score,
        -1.0
    );
}

/// The data file without its measured fields: per trial, what the seed
/// decides (instance, duration, declaration), not times or rows (the rows
/// begin with the hold while planning, whose length is measured).
fn stable(v: &serde_json::Value) -> serde_json::Value {
    let trials: Vec<serde_json::Value> = v["trials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            serde_json::json!([
                t["index"],
                t["duration"],
                t["problem_instance"],
                t["realizable"]
            ])
        })
        .collect();
    serde_json::json!({ "trialconf": v["trialconf"], "trials": trials })
}

#[test]
fn seeded_campaigns_are_reproducible_and_shards_merge() {
    let dir = temp("seed");
    let conf = dir.join("conf.json");
    std::fs::write(&conf, CONF).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let path = dir.join(name);
        let seed = if extra.contains(&"--seed") {
            vec![]
        } else {
            vec!["--seed", "7"]
        };
        let mut args = vec![
            "trials",
            conf.to_str().unwrap(),
            "-o",
            path.to_str().unwrap(),
        ];
        args.extend(seed);
        args.extend_from_slice(extra);
        let o = chainsynth(&args);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        path
    };
    let a = run("a.json", &[]);
    let b = run("b.json", &["--jobs", "2"]);
    assert_eq!(stable(&load(&a)), stable(&load(&b)));
    let shards: Vec<PathBuf> = (0..3)
        .map(|i| run(&format!("s{i}.json"), &["--shard", &format!("{i}/3")]))
        .collect();
    let merged = dir.join("merged.json");
    let mut args = vec!["merge".to_string()];
    args.extend(shards.iter().map(|p| p.to_str().unwrap().to_string()));
    args.extend(["-o".to_string(), merged.to_str().unwrap().to_string()]);
    let o = chainsynth(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (m, whole) = (stable(&load(&merged)), stable(&load(&a)));
    assert_eq!(m["trials"], whole["trials"]);
    // A different seed gives different instances.
    let c = run("c.json", &["--seed", "8"]);
    assert_ne!(stable(&load(&c))["trials"], whole["trials"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn impossible_configurations_are_bad_input() {
    let dir = temp("bad");
    let conf = dir.join("conf.json");
    std::fs::write(&conf, CONF.replace("[1, 4]", "[4, 1]")).unwrap();
    let o = chainsynth(&[
        "trials",
        conf.to_str().unwrap(),
        "-o",
        dir.join("d.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("number_goals_bounds"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gen_writes_reproducible_instances_and_trials_reads_them() {
    let dir = temp("gen");
    let out = |name: &str| dir.join(name);
    for name in ["a", "b"] {
        let o = chainsynth(&[
            "gen",
            "--seed",
            "11",
            "--count",
            "4",
            "--out",
            out(name).to_str().unwrap(),
            "--number-goals-bounds",
            "2",
            "3",
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    for k in 0..4 {
        let file = format!("{k:03}.json");
        let a = std::fs::read_to_string(out("a").join(&file)).unwrap();
        assert_eq!(
            a,
            std::fs::read_to_string(out("b").join(&file)).unwrap(),
            "same seed, same instance"
        );
        let p = spec::from_json(&file, &a).unwrap();
        assert!((2..=3).contains(&p.regions.len()));
        assert!(p.starts_at_rest() && p.period.is_some());
    }
    let conf = out("conf.json");
    std::fs::write(
        &conf,
        CONF.replace("\"number_trials\": 12", "\"number_trials\": 4"),
    )
    .unwrap();
    let data = out("data.json");
    let o = chainsynth(&[
        "trials",
        conf.to_str().unwrap(),
        "-o",
        data.to_str().unwrap(),
        "--instances",
        out("a").to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = load(&data);
    for (k, t) in v["trials"].as_array().unwrap().iter().enumerate() {
        let given = spec::from_json(
            "given",
            &std::fs::read_to_string(out("a").join(format!("{k:03}.json"))).unwrap(),
        )
        .unwrap();
        let ran = spec::from_json("ran", &t["problem_instance"].to_string()).unwrap();
        assert_eq!(ran, given, "trial {k} runs instance {k}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn timed_reach_campaigns_draw_deadlines_and_never_fail_a_declared_trial() {
    let text = CONF.replace(
        r#""number_trials": 12"#,
        r#""number_trials": 8, "deadline_bounds": [2, 40]"#,
    );
    let conf = chainsynth::trials::TrialConf::from_json("timed.json", &text).unwrap();
    let (mut declared, mut refuted) = (0, 0);
    for k in 0..8 {
        let p = chainsynth::trials::generate(&conf, 5, k);
        // The geometry is the benchmark configuration's alone.
        let plain = chainsynth::trials::TrialConf {
            deadline_bounds: None,
            ..conf.clone()
        };
        let untimed = chainsynth::trials::generate(&plain, 5, k);
        assert_eq!(
            (&p.regions, &p.obstacles, &p.init),
            (&untimed.regions, &untimed.obstacles, &untimed.init)
        );
        assert_eq!(p.timed.len(), p.regions.len());
        assert!(p
            .timed
            .iter()
            .all(|t| (0.0..=40.0).contains(&t.window().to)));
        let r = run_trial(k as u64, &p, 40, Controller::Chainsynth, None);
        assert_ne!(r.summary.score, -1.0, "trial {k}: a declared run missed");
        declared += usize::from(r.summary.realizable);
        refuted += usize::from(r.entry.record.realizable == Some(false));
    }
    assert!(
        declared > 0 && refuted > 0,
        "{declared} realizable, {refuted} refuted"
    );
    let bad = CONF.replace(r#""number_trials": 12"#, r#""deadline_bounds": [9, 3]"#);
    let e = chainsynth::trials::TrialConf::from_json("bad.json", &bad).unwrap_err();
    assert!(e.contains("deadline_bounds"), "{e}");
}
