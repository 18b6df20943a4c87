//! Numerical failure never becomes a wrong answer or an unverified run: a
//! Clarabel solve that stops short of `Solved` falls back to cell centres
//! (still certified and verified), and a Riccati solve that fails leaves a
//! proven answer without a run, reported as a failure.

use chainsynth::product::Realizability;
use chainsynth::spec;
use chainsynth::synth::{synthesize, SynthOptions};

fn problem() -> spec::Problem {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/narrow-passage.spec"
    ))
    .unwrap();
    spec::parse("narrow-passage.spec", &src).unwrap()
}

#[test]
fn an_unsolved_socp_falls_back_to_cell_centres() {
    let mut options = SynthOptions::default();
    options.plan.solver_iterations = 1;
    let run = synthesize(&problem(), &options);
    let polyline = run.polyline.as_ref().expect("planned");
    assert!(
        !polyline.optimized,
        "one iteration must not count as solved"
    );
    let check = run.check.as_ref().expect("simulated");
    assert!(check.passed(), "{:?}", check.violations.first());
    assert!(run.failure.is_none());
    // With the solver allowed to finish, the same plan is optimised.
    let run = synthesize(&problem(), &SynthOptions::default());
    assert!(run.polyline.unwrap().optimized);
}

#[test]
fn a_failed_riccati_solve_gives_no_run_and_says_why() {
    let options = SynthOptions {
        lqr_weights: (f64::NAN, 1.0),
        ..SynthOptions::default()
    };
    let run = synthesize(&problem(), &options);
    assert!(
        matches!(run.verdict, Realizability::Realizable(_)),
        "the answer stays proven"
    );
    assert!(run.trajectory.is_none() && run.check.is_none());
    let why = run.failure.expect("a failure is reported");
    assert!(
        matches!(why, chainsynth::synth::SynthFailure::Control(_)),
        "{why:?}"
    );
    let why = why.to_string();
    assert!(why.contains("Riccati") || why.contains("LQR"), "{why}");
}

#[test]
fn high_orders_fail_clearly_instead_of_running_on() {
    for order in [24, 40, 1024] {
        let src = format!("system {{ dims 1 order {order} input box [-1, 1] period 0.05 }}\nworkspace box [-10, 10]\nregion g = box [3, 4]\ninit [0]\nspec G F g\n");
        let p = spec::parse("high.spec", &src).unwrap();
        let run = synthesize(&p, &SynthOptions::default());
        assert!(
            matches!(run.verdict, Realizability::Realizable(_)),
            "order {order}"
        );
        assert!(run.trajectory.is_none(), "order {order}");
        assert!(run.failure.is_some(), "order {order}");
    }
}
