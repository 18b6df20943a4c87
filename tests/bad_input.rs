//! Malformed inputs: every file in tests/bad_input/ gets exit status 2, a
//! diagnostic that names the place (the `.expected` file holds a part of it)
//! and no panic, quickly. Spec files and JSON instances go through `check`,
//! `*.conf.json` through `trials`, `*.run.json` through `verify`. Large,
//! deep and non-UTF-8 inputs are made here.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn run(args: &[&str]) -> (Output, Duration) {
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_chainsynth"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (o, started.elapsed())
}

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_input");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.to_string_lossy().ends_with(".expected"))
        // Relative to the project folder (the binary's working directory), so
        // that diagnostics do not wrap however deep the checkout lies.
        .map(|p| Path::new("tests/bad_input").join(p.file_name().unwrap()))
        .collect();
    files.sort();
    files
}

fn args_for(file: &Path, out: &Path) -> Vec<String> {
    let f = file.to_string_lossy().into_owned();
    if f.ends_with(".conf.json") {
        vec![
            "trials".into(),
            f,
            "-o".into(),
            out.to_string_lossy().into_owned(),
        ]
    } else if f.ends_with(".run.json") {
        vec!["verify".into(), "specs/surveillance-2d.spec".into(), f]
    } else {
        vec!["check".into(), f]
    }
}

fn assert_bad_input(what: &str, o: &Output, took: Duration, expected: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: exit {:?}\n{stderr}",
        o.status.code()
    );
    assert!(!stderr.contains("panicked"), "{what} panicked:\n{stderr}");
    assert!(
        stderr.contains(expected),
        "{what}: expected `{expected}` in:\n{stderr}"
    );
    assert!(took < Duration::from_secs(5), "{what} took {took:?}");
}

#[test]
fn every_malformed_input_is_exit_2_with_its_diagnostic() {
    let bless = std::env::var_os("CHAINSYNTH_BLESS").is_some();
    let files = corpus();
    assert!(files.len() >= 60, "{} inputs", files.len());
    let out = std::env::temp_dir().join(format!("chainsynth-bad-{}.json", std::process::id()));
    for file in files {
        let args = args_for(&file, &out);
        let (o, took) = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let expected_file = file.with_file_name(format!("{name}.expected"));
        if bless {
            // The first line that names the file and a position, else the first line.
            let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
            let line = stderr
                .lines()
                .map(|l| l.trim_start_matches([' ', '×']).trim())
                .find(|l| l.contains(&name) && l.contains(':'))
                .or_else(|| stderr.lines().next())
                .unwrap_or("")
                .to_string();
            let keep = line.find(&name).map_or(line.as_str(), |i| &line[i..]);
            std::fs::write(&expected_file, format!("{keep}\n")).unwrap();
        }
        let expected = std::fs::read_to_string(&expected_file).unwrap_or_else(|_| {
            panic!(
                "{} missing: bless with CHAINSYNTH_BLESS=1",
                expected_file.display()
            )
        });
        assert_bad_input(&name, &o, took, expected.trim());
    }
    let _ = std::fs::remove_file(&out);
}

#[test]
fn made_inputs_are_exit_2_too() {
    let dir = std::env::temp_dir().join(format!("chainsynth-made-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_string_lossy().into_owned()
    };
    let header = "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\nworkspace box [-10, 10]^2\ninit [0, 0]\nregion a = box [0, 1]^2\n";
    // Non-UTF-8 bytes on line 5.
    let mut bytes = header.as_bytes().to_vec();
    bytes.extend_from_slice(b"spec F \xff\xfe a\n");
    let f = write("binary.spec", &bytes);
    let (o, t) = run(&["check", &f]);
    assert_bad_input(
        "binary.spec",
        &o,
        t,
        "binary.spec:5:8: the file is not valid UTF-8",
    );
    // A formula nested 100 000 levels deep.
    let f = write(
        "deep.spec",
        format!(
            "{header}spec {}a{}\n",
            "(".repeat(100_000),
            ")".repeat(100_000)
        )
        .as_bytes(),
    );
    let (o, t) = run(&["check", &f]);
    assert_bad_input(
        "deep.spec",
        &o,
        t,
        "formula nested more than 200 levels deep",
    );
    let (o, t) = run(&["check", &f, "--formula", &"!".repeat(100_000)]);
    assert_bad_input("deep --formula", &o, t, "nested more than");
    // A 10 MB file whose one error is at its end.
    let (mut big, _) = common::many_regions(header, "r", 10_000_000);
    big.push_str("region broken = box [2, 1]^2\n");
    let f = write("big.spec", big.as_bytes());
    let (o, t) = run(&["check", &f]);
    assert_bad_input(
        "big.spec",
        &o,
        t,
        &format!("big.spec:{}:", big.lines().count()),
    );
    // A truncated JSON instance.
    let instance = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/instances/mc-small/001.json"
    ))
    .unwrap();
    let f = write("cut.json", &instance.as_bytes()[..instance.len() / 2]);
    let (o, t) = run(&["check", &f]);
    assert_bad_input("cut.json", &o, t, "invalid JSON");
    std::fs::remove_dir_all(&dir).unwrap();
}
