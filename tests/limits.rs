//! Limits end in UNKNOWN with the reason, promptly; output files are written
//! atomically.

use std::process::Command;
use std::time::{Duration, Instant};

/// A 6-D world with 60 boxes and a formula that needs the full product: far
/// more work than a fraction of a second.
fn heavy_spec() -> String {
    let mut state: u64 = 5;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let d = 6;
    let mut s = format!("system {{ dims {d} order 2 input box [-1, 1]^{d} period 0.05 }}\nworkspace box [-10, 10]^{d}\n");
    for k in 0..60 {
        let kind = if k % 4 == 0 { "obstacle" } else { "region" };
        let factors: Vec<String> = (0..d)
            .map(|_| {
                let lo = -10.0 + 18.0 * next();
                let hi = (lo + 1.0 + 7.0 * next()).min(10.0);
                format!("[{lo:.3}, {hi:.3}]")
            })
            .collect();
        s.push_str(&format!("{kind} r{k} = box {}\n", factors.join(" x ")));
    }
    s.push_str(&format!(
        "init [{}]\nspec G F r5 & G F r6 & (!r9 U r10) & G (r13 -> F r14)\n",
        vec!["0.01"; d].join(", ")
    ));
    s
}

fn check(args: &[&str]) -> (std::process::Output, Duration) {
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_chainsynth"))
        .args(args)
        .output()
        .unwrap();
    (o, started.elapsed())
}

#[test]
fn timeout_and_cell_limits_answer_unknown() {
    let dir = std::env::temp_dir().join(format!("chainsynth-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("heavy.spec");
    std::fs::write(&file, heavy_spec()).unwrap();
    let f = file.to_str().unwrap();
    let (o, took) = check(&["check", f, "--timeout", "0.3"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(30), "{out}");
    assert!(
        out.starts_with("UNKNOWN\n") && out.contains("time limit"),
        "{out}"
    );
    // Generous for a shared CI machine; the figures in the notes are tighter.
    assert!(
        took < Duration::from_secs_f64(0.3 * 3.0 + 0.5),
        "took {took:?}"
    );
    let (o, _) = check(&["check", f, "--max-cells", "1000"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(30), "{out}");
    assert!(out.contains("more than 1000 cells"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn files_are_written_atomically() {
    let dir = std::env::temp_dir().join(format!("chainsynth-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("out.json");
    std::fs::write(&target, "old").unwrap();
    chainsynth::io::write_file(&target, b"new contents").unwrap();
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new contents");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    // A write into a missing folder fails and leaves the old file alone.
    assert!(chainsynth::io::write_file(&dir.join("missing/x.json"), b"x").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("chainsynth-limits-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `regions` boxes a0.. on a grid and the formula `spec`.
fn grid_spec(regions: usize, spec: &str) -> String {
    let mut s = String::from(
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\nworkspace box [-10, 10]^2\ninit [0, 0]\n",
    );
    for i in 0..regions {
        let (x, y) = ((i % 18) as f64 - 9.0, (i / 18 % 18) as f64 - 9.0);
        s.push_str(&format!(
            "region a{i} = box [{x}, {}] x [{y}, {}]\n",
            x + 0.5,
            y + 0.5
        ));
    }
    s.push_str(&format!("spec {spec}\n"));
    s
}

#[test]
fn formulas_that_explode_in_translation_end_in_unknown_promptly() {
    let dir = temp("explode");
    let response: Vec<String> = (0..19)
        .map(|i| format!("G(a{i} -> F a{})", i + 1))
        .collect();
    let release: Vec<String> = (0..21).map(|i| format!("a{i}")).collect();
    let fairness: Vec<String> = (0..20)
        .map(|i| format!("(G F a{i} -> G F a{})", (i + 1) % 20))
        .collect();
    for (name, spec) in [
        (
            "response",
            grid_spec(20, &(response.join(" & ") + " & G F a0")),
        ),
        ("release", grid_spec(21, &release.join(" R "))),
        ("fairness", grid_spec(20, &fairness.join(" & "))),
    ] {
        let file = dir.join(format!("{name}.spec"));
        std::fs::write(&file, spec).unwrap();
        let (o, took) = check(&["check", file.to_str().unwrap(), "--timeout", "2"]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(30), "{name}: {out}");
        assert!(out.starts_with("UNKNOWN\n"), "{name}: {out}");
        // Generous for a shared CI machine (the bar is 1.3 x + 0.5 s).
        assert!(took < Duration::from_secs(10), "{name} took {took:?}");
    }
    let xor: Vec<String> = (0..12).map(|i| format!("G F a{i}")).collect();
    let (o, took) = check(&["translate", &xor.join(" xor "), "--timeout", "2"]);
    assert_eq!(o.status.code(), Some(30));
    assert!(took < Duration::from_secs(10), "xor chain took {took:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_memory_budget_ends_in_unknown_not_an_abort() {
    let dir = temp("memory");
    let d = 300;
    let file = dir.join("wide.spec");
    std::fs::write(
        &file,
        format!(
            "system {{ dims {d} order 1 input box [-1, 1]^{d} period 0.05 }}\nworkspace box [-10, 10]^{d}\ninit [{}]\nregion g = box [1, 2]^{d}\nobstacle o = box [-0.5, 0.5]^{} x [3, 4]\nspec G F g\n",
            vec!["0"; d].join(", "),
            d - 1
        ),
    )
    .unwrap();
    let (o, _) = check(&["check", file.to_str().unwrap(), "--max-memory", "32"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(30),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("memory budget of 32 MiB"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn extreme_numbers_give_reasons_not_crashes() {
    let dir = temp("extreme");
    let world = "workspace box [-10, 10]^2 region g = box [3, 4]^2 init [0, 0] spec G F g";
    let write = |name: &str, system: &str| {
        let file = dir.join(name);
        std::fs::write(&file, format!("{system} {world}")).unwrap();
        file.to_str().unwrap().to_string()
    };
    let tiny_u = write(
        "tiny-u.spec",
        "system { dims 2 order 2 input box [-1e-300, 1e-300]^2 period 0.05 }",
    );
    let tiny_period = write(
        "tiny-period.spec",
        "system { dims 2 order 2 input box [-1, 1]^2 period 1e-12 }",
    );
    let fine = write(
        "fine.spec",
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }",
    );
    for args in [
        vec!["synth", &tiny_u],
        vec!["synth", &tiny_period],
        vec!["synth", &fine, "--duration", "1e12"],
        vec!["synth", &fine, "--cycles", "1000000000"],
    ] {
        let (o, _) = check(&args);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{args:?}: {out}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            out.starts_with("REALIZABLE") && out.contains("failure:"),
            "{args:?}: {out}"
        );
        assert!(out.contains("limit"), "{args:?}: {out}");
    }
    let zero_u = write(
        "zero-u.spec",
        "system { dims 2 order 2 input box [0, 0]^2 period 0.05 }",
    );
    let (o, _) = check(&["check", &zero_u]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(30), "{out}");
    assert!(out.contains("0 is not in the interior"), "{out}");
    let (o, _) = check(&["check", &zero_u, "--json"]);
    let answer: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(answer["unknown"], "unsupported", "{answer}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn absurd_campaigns_are_refused_at_the_count() {
    let dir = temp("campaign");
    let conf = dir.join("conf.json");
    std::fs::write(
        &conf,
        r#"{"version": 0, "problem_domain": "integrator_chains",
 "number_trials": 1000000000000000000, "output_dim_bounds": [1, 3], "number_integrators_bounds": [1, 3], "number_goals_bounds": [1, 10], "number_obstacles_bounds": [0, 4], "period_bounds": [0.01, 0.05], "Y": [10], "U": [1], "duration_bounds": [30, 60]}"#,
    )
    .unwrap();
    let out = dir.join("data.json");
    let (o, took) = check(&[
        "trials",
        conf.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("conf.json:2:2: number_trials"), "{stderr}");
    assert!(took < Duration::from_secs(5));
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
