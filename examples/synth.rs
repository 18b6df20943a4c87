//! Synthesizes and verifies a run for one spec file through the library:
//! `cargo run --example synth -- specs/surveillance-2d.spec`.

use chainsynth::synth::{synthesize, SynthOptions};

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
    let run = synthesize(&problem, &SynthOptions::default());
    println!("{}: {}", run.verdict.verdict(), run.reason);
    if let Some(check) = &run.check {
        println!(
            "every goal visited {} times, {} violations, formula holds: {:?}, first cycle: {:.2?} s",
            check.all_visited_at.len(),
            check.violations.len(),
            check.formula_holds,
            check.all_visited_at.first()
        );
    }
    match &run.failure {
        Some(why) => println!("no verified run: {why}"),
        None if run.verified() => println!("verified"),
        None => {}
    }
}
