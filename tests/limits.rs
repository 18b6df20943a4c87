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
