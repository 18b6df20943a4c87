//! The `chainsynth` binary: answers and exit statuses, JSON output, other
//! formulas over one world, golden HOA output, and bad input.

mod common;
use common::chainsynth;

use std::path::Path;
use std::process::Output;

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn check_prints_the_answer_first_and_exits_by_convention() {
    let o = chainsynth(&["check", "specs/surveillance-2d.spec"]);
    assert_eq!(o.status.code(), Some(10));
    assert!(stdout(&o).starts_with("REALIZABLE\n"));
    let o = chainsynth(&["check", "specs/start-in-obstacle.spec"]);
    assert_eq!(o.status.code(), Some(20));
    assert_eq!(stdout(&o), "UNREALIZABLE\nthe start lies inside crate\n");
    let o = chainsynth(&["check", "specs/goal-in-obstacle.spec"]);
    assert_eq!(
        stdout(&o),
        "UNREALIZABLE\ngoal_0 is covered by left and right\n"
    );
    let o = chainsynth(&["check", "specs/polytope-obstacle.spec"]);
    assert_eq!(o.status.code(), Some(10));
    let o = chainsynth(&["check", "specs/polytope-3d.spec"]);
    assert_eq!(o.status.code(), Some(10));
    assert!(stdout(&o).starts_with("REALIZABLE\na lasso of "));
    let o = chainsynth(&["check", "specs/slanted-wall-3d.spec"]);
    assert_eq!(o.status.code(), Some(20));
    assert!(stdout(&o).contains("bisected into"));
}

#[test]
fn check_takes_another_formula_and_prints_json() {
    let o = chainsynth(&[
        "check",
        "specs/touching-regions.spec",
        "--formula",
        "G !a & F b",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(10));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["verdict"], "REALIZABLE");
    assert_eq!(v["formula"], "G !a & F b");
    let o = chainsynth(&["check", "specs/touching-regions.spec", "--formula", "F c"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`c` is not a declared region"));
}

#[test]
fn translation_limits_end_in_unknown() {
    let o = chainsynth(&["translate", "F (a & F (b & F c))", "--timeout", "0"]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stdout(&o).starts_with("UNKNOWN\n"));
}

#[test]
fn limits_end_in_unknown() {
    let o = chainsynth(&["check", "specs/touching-regions.spec", "--max-cells", "3"]);
    assert_eq!(o.status.code(), Some(30));
    assert!(stdout(&o).contains("--max-cells"));
}

#[test]
fn certificates_are_written() {
    let dir = std::env::temp_dir().join(format!("chainsynth-cert-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cert = dir.join("c.json");
    let o = chainsynth(&[
        "check",
        "specs/goal-walled-off.spec",
        "--certificate",
        cert.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(20));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cert).unwrap()).unwrap();
    assert_eq!(v["verdict"], "UNREALIZABLE");
    assert_eq!(v["refutation"]["kind"], "goal-unreachable");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn family(name: &str) -> String {
    match name {
        "surveillance-3" => "G !o & G F g1 & G F g2 & G F g3".into(),
        "sequence-3" => "F (g1 & F (g2 & F g3))".into(),
        "ordered-3" => "(!g2 U g1) & (!g3 U g2) & F g3".into(),
        "return-home-2" => "G !o & F (g1 & F (g2 & F G home))".into(),
        "recurrence-persistence" => "G F a & F G b".into(),
        other => panic!("unknown family {other}"),
    }
}

#[test]
fn translations_match_golden_hoa() {
    let bless = std::env::var_os("CHAINSYNTH_BLESS").is_some();
    for name in [
        "surveillance-3",
        "sequence-3",
        "ordered-3",
        "return-home-2",
        "recurrence-persistence",
    ] {
        for buchi in [false, true] {
            let f = family(name);
            let mut args = vec!["translate", f.as_str()];
            if buchi {
                args.push("--buchi");
            }
            let o = chainsynth(&args);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            let file = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/golden")
                .join(format!("{name}{}.hoa", if buchi { "-buchi" } else { "" }));
            if bless {
                std::fs::write(&file, stdout(&o)).unwrap();
            }
            let golden = std::fs::read_to_string(&file).unwrap_or_else(|_| {
                panic!("{} missing: run with CHAINSYNTH_BLESS=1", file.display())
            });
            assert_eq!(stdout(&o), golden, "{name} (buchi: {buchi})");
        }
    }
}

#[test]
fn bad_input_is_exit_2_with_a_diagnostic() {
    let o = chainsynth(&["translate", "G (a -> X b)"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("stutter"));
    let deep = "!".repeat(100_000) + "a";
    let o = chainsynth(&["translate", &deep]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nested more than"));
    let o = chainsynth(&["check", "no/such/file.spec"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read"));
    let dir = std::env::temp_dir().join(format!("chainsynth-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let binary = dir.join("binary.spec");
    std::fs::write(&binary, b"system { dims 1 \xff\xfe }").unwrap();
    let o = chainsynth(&["check", binary.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("1:17: the file is not valid UTF-8"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fmt_prints_instances_as_specs() {
    let o = chainsynth(&["fmt", "tests/data/instances/mc-small/001.json"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("spec G !(obstacle_0 | obstacle_1 | obstacle_2) & G F goal_0"));
}
