//! Synthesis end to end: every realizable shared instance synthesizes and
//! verifies in both stepping models; disturbances below the margin stay
//! verified; a run report with a sample moved into an obstacle, or an input
//! beyond U, is rejected by `verify`.

mod common;
use common::chainsynth;

use chainsynth::control::Model;
use chainsynth::product::Realizability;
use chainsynth::sim::{MotionKind, SimOptions};
use chainsynth::spec::{self, Problem};
use chainsynth::synth::{synthesize, MovingSearch, SynthOptions};

fn realizable(instances: Vec<common::Labelled>) -> Vec<(String, Problem)> {
    instances
        .into_iter()
        .filter(|c| c.realizable)
        .map(|c| (c.name, c.problem))
        .collect()
}

fn options(model: Model) -> SynthOptions {
    SynthOptions {
        sim: SimOptions {
            model,
            ..SimOptions::default()
        },
        ..SynthOptions::default()
    }
}

#[test]
fn every_realizable_benchmark_instance_verifies_in_both_models() {
    let instances = realizable(common::labelled(&common::BENCHMARK_SETS));
    assert_eq!(instances.len(), 14 + 3 + 17 + 12 + 1 + 4);
    assert_all_verify(&instances);
}

#[test]
#[ignore = "needs the full data set: CHAINSYNTH_SHARED=DIR cargo test -- --ignored"]
fn every_realizable_benchmark_instance_verifies_in_both_models_on_shared_data() {
    let root = common::shared();
    let instances = realizable(common::labelled_in(&root, &common::BENCHMARK_SETS));
    assert_eq!(instances.len(), 61 + 35 + 40 + 24 + 8 + 6);
    assert_all_verify(&instances);
}

fn assert_all_verify(instances: &[(String, Problem)]) {
    for model in [Model::Euler, Model::Zoh] {
        for (name, p) in instances {
            let run = synthesize(p, &options(model));
            assert!(
                matches!(run.verdict, Realizability::Realizable(_)),
                "{name}"
            );
            let check = run
                .check
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: {:?}", run.failure));
            assert!(
                check.violations.is_empty(),
                "{name} {model:?}: {:?}",
                &check.violations[..check.violations.len().min(3)]
            );
            assert_eq!(check.formula_holds, Some(true), "{name} {model:?}");
            assert!(check.periodic, "{name} {model:?}");
            assert!(run.failure.is_none(), "{name}: {:?}", run.failure);
        }
    }
}

/// Includes formulas that hold only on a face or at a corner (a set of
/// measure zero): the run must reach and keep such points exactly.
#[test]
fn every_realizable_world_formula_verifies_in_both_models() {
    let mut verified = 0;
    for (line, p, realizable) in common::world_cases() {
        if !realizable {
            continue;
        }
        for model in [Model::Euler, Model::Zoh] {
            let run = synthesize(&p, &options(model));
            let check = run.check.as_ref().expect("simulated");
            assert!(
                check.violations.is_empty(),
                "{line} {model:?}: {:?}",
                check.violations.first()
            );
            assert_eq!(check.formula_holds, Some(true), "{line} {model:?}");
            assert!(run.failure.is_none(), "{line} {model:?}: {:?}", run.failure);
            verified += 1;
        }
    }
    assert_eq!(verified, 2 * 20);
}

#[test]
fn bounded_disturbance_below_the_margin_stays_verified() {
    let p = common::shipped_spec("surveillance-2d.spec");
    let mut o = options(Model::Euler);
    o.sim.disturbance = 1e-4;
    o.plan.clearance = 0.05;
    let run = synthesize(&p, &o);
    let check = run.check.unwrap();
    // The disturbance is outside the model, so rows do not follow the nominal
    // stepping; every other constraint must still hold.
    let unsafe_: Vec<_> = check
        .violations
        .iter()
        .filter(|v| !v.what.contains("does not follow"))
        .collect();
    assert!(unsafe_.is_empty(), "{:?}", unsafe_.first());
    assert!(
        check
            .violations
            .iter()
            .any(|v| v.what.contains("does not follow")),
        "the disturbance was applied"
    );
    assert_eq!(check.formula_holds, Some(true));
    assert!(check.all_visited_at.len() >= 2);
}

#[test]
fn verify_rejects_tampered_run_reports() {
    let dir = std::env::temp_dir().join(format!("chainsynth-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = dir.join("run.json");
    let svg = dir.join("plot.svg");
    let spec = "specs/surveillance-2d.spec";
    let o = chainsynth(&[
        "synth",
        spec,
        "-o",
        run.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(10),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("verification: passed"));
    // Its start lies on a cell's boundary and its corridor crosses a face
    // stage: it still moves through the corridor, not by blending.
    assert!(String::from_utf8_lossy(&o.stdout).contains("through the corridor"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let o = chainsynth(&["verify", spec, run.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&run).unwrap()).unwrap();
    let d = 2;
    let tamper = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut r = report.clone();
        edit(&mut r);
        let path = dir.join("tampered.json");
        std::fs::write(&path, r.to_string()).unwrap();
        chainsynth(&["verify", spec, path.to_str().unwrap()])
    };
    // A sample moved into the wall (x in [1, 2], y in [-10, 3]).
    let o = tamper(&|r| {
        r["trajectory"][40][2 + d] = 1.5.into();
        r["trajectory"][40][3 + d] = 0.0.into();
    });
    assert_eq!(o.status.code(), Some(20));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("inside wall"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // An input beyond U.
    let o = tamper(&|r| r["trajectory"][40][2] = 1.5.into());
    assert_eq!(o.status.code(), Some(20));
    assert!(String::from_utf8_lossy(&o.stdout).contains("leaves U"));
    // A malformed report is bad input.
    let o = tamper(&|r| r["trajectory"][3] = serde_json::json!([1, 2]));
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Around a wall, a second-order chain blends past the corner waypoints
/// instead of stopping at each, and moving through the corridor of free
/// boxes is faster still: every run verifies and uses the motion asked for.
#[test]
fn blending_and_the_corridor_are_faster_and_verify() {
    let p = spec::parse(
        "l.spec",
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }
         workspace box [-10, 10]^2
         region home = box [-9, -8]^2
         region far = box [8, 9] x [-9, -8]
         obstacle wall = box [-7, 7] x [-10, 6]
         init [-8.5, -8.5]
         spec G F far & G F home",
    )
    .unwrap();
    let first_cycle = |motion: MotionKind| {
        let run = synthesize(
            &p,
            &SynthOptions {
                motion,
                ..SynthOptions::default()
            },
        );
        assert!(run.verified(), "{motion:?}: {:?}", run.failure);
        assert_eq!(run.motion, Some(motion));
        run.check.unwrap().all_visited_at[0]
    };
    let stopping = first_cycle(MotionKind::Stop);
    let blended = first_cycle(MotionKind::Blend);
    let corridor = first_cycle(MotionKind::Corridor);
    assert!(
        blended < 0.95 * stopping && corridor < 0.9 * blended,
        "corridor {corridor:.2} s, blended {blended:.2} s, stopping {stopping:.2} s"
    );
}

/// A trial window that sees every goal but closes no cycle keeps the
/// corridor's run (every goal seen, nothing violated, not called verified)
/// instead of falling back to stopping at waypoints, which in 10 s sees
/// only the first goal.
#[test]
fn a_window_too_short_for_a_cycle_keeps_the_fastest_safe_run() {
    let p = common::shipped_spec("surveillance-1d.spec");
    let run = synthesize(
        &p,
        &SynthOptions {
            sim: SimOptions {
                duration: Some(10.0),
                ..SimOptions::default()
            },
            ..SynthOptions::default()
        },
    );
    assert_eq!(run.motion, Some(MotionKind::Corridor));
    assert!(!run.verified());
    assert!(matches!(
        run.failure,
        Some(chainsynth::synth::SynthFailure::NoCompleteCycle)
    ));
    let check = run.check.unwrap();
    assert!(check.violations.is_empty() && check.formula_holds.is_none());
    assert!(check.all_visited_at[0] < 10.0, "{:?}", check.all_visited_at);
}

/// Two goals that overlap only in a thin sliver: the witness visits both
/// there, its alternative visits each where it is wide. The triple
/// integrator threads the sliver in 12.3 s and sweeps past the wide parts
/// in 6.7 s, so synthesis runs the alternative, and reports its lasso. The
/// searches are given time enough to finish in a debug build under load.
#[test]
fn the_lasso_that_sees_every_goal_sooner_is_run() {
    let p = common::shipped_spec("overlapping-goals.spec");
    let options = searching(8);
    let run = synthesize(&p, &options);
    assert!(run.verified(), "{:?}", run.failure);
    assert_eq!(run.motion, Some(MotionKind::Corridor));
    let (Realizability::Realizable(shared), _) =
        chainsynth::product::decide(&p, &Default::default())
    else {
        panic!("the spec is realizable");
    };
    let own = shared.alternative.as_deref().expect("goals share a visit");
    assert!(own.visits.len() > shared.visits.len());
    assert_eq!(
        run.witness().map(|w| w.visits.len()),
        Some(own.visits.len())
    );
    let seen = run.check.unwrap().all_visited_at[0];
    assert!(seen < 10.0, "every goal seen at {seen} s");
}

/// A requested clearance keeps the run further from the obstacles, and the
/// check states a lower bound on the distance that the samples confirm.
#[test]
fn a_requested_clearance_is_kept_and_reported() {
    let p = common::shipped_spec("surveillance-2d.spec");
    let clearance = |c: f64| {
        let mut o = SynthOptions::default();
        o.plan.margin = o.plan.margin.max(c);
        o.plan.clearance = o.plan.clearance.max(c);
        o.clearance = c;
        let run = synthesize(&p, &o);
        assert!(run.verified(), "{:?}", run.failure);
        let trajectory = run.trajectory.unwrap();
        let bound = run.check.unwrap().clearance.unwrap();
        // The bound is below every sample's distance to every obstacle.
        for x in &trajectory.states {
            for o in &p.obstacles {
                let b = o.shape.as_box().unwrap();
                let gap: f64 = (0..2)
                    .map(|j| (b.lo[j] - x[j]).max(x[j] - b.hi[j]).max(0.0).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    bound <= gap + 1e-12,
                    "bound {bound} above a sample at {gap}"
                );
            }
        }
        bound
    };
    let (plain, kept) = (clearance(0.0), clearance(1.0));
    assert!(kept > plain && kept > 0.1, "plain {plain}, kept {kept}");
}

/// A world of tests/data/worlds, a spec file or a JSON instance.
fn world(name: &str) -> Problem {
    data_problem(&format!("worlds/{name}"))
}

/// A spec file or a JSON instance of tests/data, by its path there.
fn data_problem(relative: &str) -> Problem {
    let path = common::data().join(relative);
    let src = std::fs::read_to_string(&path).unwrap();
    spec::parse_any(relative, &src, spec::detect_format(&path, &src)).unwrap()
}

/// The default options, the corridor searched for `seconds` whatever the
/// motion's length, while the chain is held: time enough to finish in a
/// debug build under load. No search is made while the chain moves, so
/// what is measured is that one search.
fn searching(seconds: u64) -> SynthOptions {
    SynthOptions {
        search_budget: chainsynth::sim::SearchBudget {
            floor: std::time::Duration::from_secs(seconds),
            share: 0.0,
        },
        moving_search: MovingSearch {
            rounds: 0,
            ..SynthOptions::default().moving_search
        },
        ..SynthOptions::default()
    }
}

/// Doors 1e-3 wide in a 2x3 maze: the answer is realizable and the run
/// through the doors verifies.
#[test]
fn thin_doors_synthesize_and_verify() {
    let p = world("maze-thin-doors.spec");
    let run = synthesize(&p, &SynthOptions::default());
    assert!(matches!(run.verdict, Realizability::Realizable(_)));
    assert!(run.verified(), "{:?}", run.failure);
}

/// mc-small 041 (first order, eight goals). Its motion once saw every goal
/// 20.9 to 23.9 s after the hold (18.9 s given four times the search
/// budget): the polyline its time shares came from counted the legs after
/// the last visit as much as those before, and the shares rounded per axis
/// found no motion at full speed. At full speed along the polyline that
/// comes first to the last visit it takes 18.3 s. Timed from the end of the
/// hold, which a slow build makes longer.
#[test]
fn a_first_order_run_goes_to_its_last_visit_at_full_speed() {
    let seen = seen_after_the_hold("mc-small-041.json", &SynthOptions::default());
    assert!(seen < 18.6, "every goal seen {seen} s after the hold");
}

/// When the verified corridor run of a vendored world sees every goal,
/// timed from the end of its hold.
fn seen_after_the_hold(name: &str, options: &SynthOptions) -> f64 {
    let p = world(name);
    let run = synthesize(&p, options);
    assert!(run.verified(), "{:?}", run.failure);
    assert_eq!(run.motion, Some(MotionKind::Corridor));
    let dt = p.period.expect("the instance has a period");
    run.check.unwrap().all_visited_at[0] - run.hold_steps as f64 * dt
}

/// A fresh instance of the mc-small set (`chainsynth gen --conf
/// benches/results/trialconf-mc-small-300.json --seed 1049`; first order,
/// eight large goals in the plane, no obstacles). Its tour was ordered by
/// legs measured to each visit's nearest point while the next leg left
/// from the visit's own point, and every goal was seen 14.44 s after the
/// hold. Measured as it is run, with the visits placed by the linear
/// program, the lasso with a visit per goal takes the best order and
/// places (13.79 s of straight legs, proven by
/// `benches/first_order_tour_bound.py`), and the run sees every goal
/// 13.96 s after the hold.
#[test]
fn a_first_order_tour_through_large_goals_is_ordered_as_it_is_run() {
    let seen = seen_after_the_hold("mc-small-seed-1049.json", &SynthOptions::default());
    assert!(
        (13.79..14.25).contains(&seen),
        "every goal seen {seen} s after the hold"
    );
}

/// A fresh instance of the dense set (`chainsynth gen --conf
/// benches/results/trialconf-dense-200.json --seed 1222`; order 2, two
/// goals in 3-D). The search made while the chain is held is starved (a
/// millisecond: the first motion found, and a few bisection steps), and
/// every goal is seen 15.5 s after the hold. The motion is kept for the
/// samples the chain runs in a round, and the rest is searched again from
/// the state there while they run: in two rounds, 11.4 s, and the run
/// verifies. The searches settle well within their rounds, so the figures
/// are the same in every run.
#[test]
fn the_motion_is_searched_again_while_the_chain_runs_it() {
    let budget = |floor: std::time::Duration| chainsynth::sim::SearchBudget { floor, share: 0.0 };
    let held = SynthOptions {
        search_budget: budget(std::time::Duration::from_millis(1)),
        moving_search: MovingSearch {
            rounds: 0,
            ..SynthOptions::default().moving_search
        },
        ..SynthOptions::default()
    };
    let held = seen_after_the_hold("dense-seed-1222.json", &held);
    let moving = SynthOptions {
        // Half of it is spent while the chain is held, as with `held`.
        search_budget: budget(std::time::Duration::from_millis(2)),
        moving_search: MovingSearch {
            window: std::time::Duration::from_secs(3),
            rounds: 2,
        },
        ..SynthOptions::default()
    };
    let moving = seen_after_the_hold("dense-seed-1222.json", &moving);
    assert!(
        moving < 0.9 * held,
        "every goal seen after {moving} s, {held} s held alone"
    );
}

/// mc-small 095 (first order, six goals). The stages after its first
/// cycle's last visit started with time to brake, which a first-order chain
/// does not need, and each cycle after the first lasted 62.0 s; started at
/// 1.2 times their time at full speed, 31.5 s. The first cycle is the same.
#[test]
fn a_first_order_run_s_later_cycles_are_not_held_back() {
    let p = world("mc-small-095.json");
    let run = synthesize(&p, &SynthOptions::default());
    assert!(run.verified(), "{:?}", run.failure);
    let seen = run.check.unwrap().all_visited_at;
    assert!(seen.len() >= 2, "{seen:?}");
    let period = seen[1] - seen[0];
    assert!(period < 40.0, "the second cycle took {period} s");
}

/// mc-small 095 (first order, six goals). Its legs, crossing each passage
/// at the point nearest where they entered the cell before, moved one axis
/// at a time through runs of thin cells, and it saw every goal 26.3 s after
/// the hold. The same lasso with its legs crossing towards their visits
/// moves diagonally, at no extra length, and sees them all 24.0 s after it.
#[test]
fn a_first_order_run_takes_the_lasso_crossing_towards_its_visits_when_sooner() {
    let seen = seen_after_the_hold("mc-small-095.json", &SynthOptions::default());
    assert!(seen < 25.0, "every goal seen {seen} s after the hold");
}

/// dense 090 (order 3, one goal, down a column 1.05 wide from the band
/// above it). Its witness's search drops the stage where the band meets the
/// column, so the run turns that corner inside the column, and sees the
/// goal 6.10 s after the hold however long it searches. Searched through
/// every stage, the run swings through the corner's own stage and sees it
/// after 5.49 s: synthesis races the two searches and runs the sooner. The
/// searches are given time enough to finish in a debug build under load.
#[test]
fn a_chain_of_order_three_turns_a_corner_through_its_own_stage_when_sooner() {
    let options = searching(2);
    let seen = seen_after_the_hold("dense-090.json", &options);
    assert!(seen < 5.8, "the goal seen {seen} s after the hold");
}

/// mc-small 018 (order 2, eight goals in 3-D). The first search spends its
/// time on the first cycle: the stages after its last visit begin with
/// time to spare and are shortened last, and each pass of the cycle lasted
/// 22.0 to 29.0 s over four runs. Searched again on its own while the first
/// pass runs, from the state where that pass began, the cycle took 18.0 to
/// 20.8 s (19.2 s with the budget below). Every pass after the first runs it, so the periodic part of the
/// run begins once the first pass is over, after every goal was first seen.
#[test]
fn the_cycle_after_the_first_pass_is_searched_again_on_its_own() {
    let p = data_problem("instances/mc-small/018.json");
    let options = searching(2);
    let run = synthesize(&p, &options);
    assert!(run.verified(), "{:?}", run.failure);
    let dt = p.period.expect("the instance has a period");
    let starts = &run.trajectory.as_ref().unwrap().cycle_starts;
    let seen = run.check.unwrap().all_visited_at;
    assert!(starts[0] as f64 * dt > seen[0], "{starts:?} {seen:?}");
    let period = (starts[1] - starts[0]) as f64 * dt;
    assert!(period < 21.9, "each pass after the first takes {period} s");
}
