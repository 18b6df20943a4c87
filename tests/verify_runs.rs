//! `verify FILE RUN.json` cannot be fooled: a report is VALID only when the
//! formula was evaluated on complete cycles of a trajectory of FILE's very
//! instance, declared realizable, stamped by the period, of a known version.
//! Every tampering below was seen to pass before; each must now be rejected.

mod common;
use common::chainsynth;

use serde_json::{json, Value};

const SPEC: &str = "specs/surveillance-2d.spec";

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("chainsynth-verify-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn verify(spec: &str, report: &Value, dir: &std::path::Path) -> (Option<i32>, String) {
    let path = dir.join("report.json");
    std::fs::write(&path, report.to_string()).unwrap();
    let o = chainsynth(&["verify", spec, path.to_str().unwrap()]);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.code(), text)
}

#[test]
fn tampered_run_reports_are_invalid_and_the_untouched_one_valid() {
    let dir = temp("tamper");
    let run = dir.join("run.json");
    let o = chainsynth(&["synth", SPEC, "-o", run.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(10),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&run).unwrap()).unwrap();
    let (code, text) = verify(SPEC, &report, &dir);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.starts_with("VALID"), "{text}");

    let rows = report["trajectory"].as_array().unwrap().len();
    let cycles: Vec<u64> = report["chainsynth"]["cycle_starts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    let first_cycle = cycles[1] as usize;
    let d = 2;
    type Edit = Box<dyn Fn(&mut Value)>;
    let edits: Vec<(&str, Edit, &str)> = vec![
        (
            "a robot that never moves",
            Box::new(move |r| {
                for row in r["trajectory"].as_array_mut().unwrap() {
                    let row = row.as_array_mut().unwrap();
                    for v in row.iter_mut().skip(2) {
                        *v = json!(0.0);
                    }
                }
            }),
            "formula does not hold",
        ),
        (
            "cut before the first cycle ends",
            Box::new(move |r| {
                r["trajectory"]
                    .as_array_mut()
                    .unwrap()
                    .truncate(first_cycle - 2)
            }),
            "complete cycle",
        ),
        (
            "one row",
            Box::new(|r| r["trajectory"].as_array_mut().unwrap().truncate(1)),
            "complete cycle",
        ),
        (
            "no rows",
            Box::new(|r| r["trajectory"] = json!([])),
            "no trajectory",
        ),
        (
            "no trajectory key",
            Box::new(|r| {
                r.as_object_mut().unwrap().remove("trajectory");
            }),
            "no trajectory",
        ),
        (
            "cycle_starts truncated",
            Box::new(|r| {
                r["chainsynth"]["cycle_starts"]
                    .as_array_mut()
                    .unwrap()
                    .truncate(1)
            }),
            "complete cycle",
        ),
        (
            "cycle_starts removed",
            Box::new(|r| r["chainsynth"]["cycle_starts"] = Value::Null),
            "complete cycle",
        ),
        (
            "Xinit moved",
            Box::new(|r| r["problem_instance"]["Xinit"][0] = json!(0.5)),
            "Xinit",
        ),
        (
            "period changed",
            Box::new(|r| r["problem_instance"]["period"] = json!(0.04)),
            "period",
        ),
        (
            "an obstacle removed",
            Box::new(|r| {
                r["problem_instance"]["obstacles"]
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
            "obstacles",
        ),
        (
            "goal labels swapped",
            Box::new(|r| {
                let goals = r["problem_instance"]["goals"].as_array_mut().unwrap();
                let (a, b) = (goals[0]["label"].clone(), goals[1]["label"].clone());
                goals[0]["label"] = b;
                goals[1]["label"] = a;
            }),
            "goals",
        ),
        (
            "declared unrealizable",
            Box::new(|r| r["realizable"] = json!(false)),
            "realizable",
        ),
        (
            "verdict UNREALIZABLE",
            Box::new(|r| r["chainsynth"]["verdict"] = json!("UNREALIZABLE")),
            "UNREALIZABLE",
        ),
        (
            "all stamps zero",
            Box::new(|r| {
                for row in r["trajectory"].as_array_mut().unwrap() {
                    row[0] = json!(0);
                    row[1] = json!(0);
                }
            }),
            "stamped",
        ),
        (
            "version 7",
            Box::new(|r| r["version"] = json!(7)),
            "version",
        ),
        (
            "dt changed",
            Box::new(|r| r["chainsynth"]["dt"] = json!(-0.05)),
            "period",
        ),
        (
            "another formula",
            Box::new(|r| r["chainsynth"]["formula"] = json!("G F goal_0")),
            "the run is for",
        ),
        (
            "a sample inside the wall",
            Box::new(move |r| {
                r["trajectory"][40][2 + d] = json!(1.5);
                r["trajectory"][40][3 + d] = json!(0.0);
            }),
            "inside wall",
        ),
        (
            "an input beyond U",
            Box::new(|r| r["trajectory"][40][2] = json!(1.5)),
            "leaves U",
        ),
    ];
    assert!(rows > first_cycle);
    for (what, edit, expected) in edits {
        let mut r = report.clone();
        edit(&mut r);
        let (code, text) = verify(SPEC, &r, &dir);
        assert_eq!(code, Some(20), "{what}: {text}");
        assert!(text.starts_with("INVALID"), "{what}: {text}");
        assert!(
            text.contains(expected),
            "{what}: expected `{expected}` in {text}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn synth_exits_10_only_for_a_verified_run() {
    let dir = temp("exit");
    // Too short for a complete cycle: the formula is never evaluated.
    let run = dir.join("short.json");
    let o = chainsynth(&[
        "synth",
        SPEC,
        "--duration",
        "5",
        "-o",
        run.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_ne!(o.status.code(), Some(10), "{stdout}");
    assert!(stdout.contains("not evaluated"), "{stdout}");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&run).unwrap()).unwrap();
    assert!(!report["chainsynth"]["failure"].is_null());
    let (code, text) = verify(SPEC, &report, &dir);
    assert_eq!(code, Some(20), "{text}");

    // A failed synthesis (the Riccati solve is refused at order 21) writes a
    // report without rows, which does not verify.
    let spec = dir.join("order21.spec");
    std::fs::write(
        &spec,
        "system { dims 1 order 21 input box [-1, 1] period 0.05 } workspace box [-10, 10]
         region goal = box [3, 4] init [0; 21] spec G F goal",
    )
    .unwrap();
    let text = std::fs::read_to_string(&spec).unwrap().replace(
        "init [0; 21]",
        &format!("init [{}]", vec!["0"; 21].join(", ")),
    );
    std::fs::write(&spec, text).unwrap();
    let run = dir.join("order21.json");
    let o = chainsynth(&["synth", spec.to_str().unwrap(), "-o", run.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&run).unwrap()).unwrap();
    assert!(report.get("trajectory").is_none(), "no rows claimed");
    let (code, text) = verify(spec.to_str().unwrap(), &report, &dir);
    assert_eq!(code, Some(20), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}
