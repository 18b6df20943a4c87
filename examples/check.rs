//! Decides one spec file through the library: `cargo run --example check -- specs/surveillance-2d.spec`.

use chainsynth::product::{decide, reason, DecideOptions};

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "specs/surveillance-2d.spec".into());
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let problem = match chainsynth::spec::parse(&path, &text) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{}", e.render_plain());
            std::process::exit(2);
        }
    };
    let (answer, stats) = decide(&problem, &DecideOptions::default());
    println!("{}", answer.verdict());
    println!("{}", reason(&answer, &problem));
    println!(
        "proven after {:.1} us by the {:?} method over {} cells",
        stats.proven_seconds * 1e6,
        stats.method,
        stats.cells
    );
    std::process::exit(answer.verdict().exit_code());
}
