//! Timed reach: answers against a brute-force oracle of the physical bound,
//! deadlines checked on hand-made trajectories, and deadline certificates
//! that must fail when tampered with.

use chainsynth::certificate::{Certificate, Refutation, Verdict};
use chainsynth::control::Model;
use chainsynth::product::DecideOptions;
use chainsynth::spec;
use chainsynth::synth::check;
use chainsynth::verify::{
    verify_certificate, verify_run_report, verify_trajectory, CertificateCheck, RunCheck, Stepping,
};
use proptest::prelude::*;

fn parse(src: &str) -> spec::Problem {
    spec::parse("t.spec", src).unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

/// The oracle, written apart from the producer: with every derivative zero
/// at the start and |u_j| <= umax_j, axis j cannot move farther than
/// umax_j t^r / r! by time t (induction on the chain, or the Euler sum
/// C(n, r) dt^r umax). So the earliest time the goal box can be reached is
/// at least the largest over axes of (r! gap_j / umax_j)^(1/r), gap_j being
/// how far the goal lies from the start along axis j. Without obstacles in
/// 1-D this is the exact minimum (full input towards the goal).
fn earliest_bound(start: &[f64], goal: &[(f64, f64)], umax: f64, order: u32) -> f64 {
    let factorial: f64 = (1..=order).map(f64::from).product();
    start
        .iter()
        .zip(goal)
        .map(|(&s, &(lo, hi))| {
            let gap = (lo - s).max(s - hi).max(0.0);
            (factorial * gap / umax).powf(1.0 / f64::from(order))
        })
        .fold(0.0, f64::max)
}

fn world(dims: usize, order: u32, goal: &[(f64, f64)], deadline: f64) -> String {
    let bounds: Vec<String> = goal.iter().map(|(l, h)| format!("[{l}, {h}]")).collect();
    let zeros = vec!["0"; dims].join(", ");
    format!(
        "system {{ dims {dims} order {order} input box [-1, 1]^{dims} period 0.05 }}
         workspace box [-20, 20]^{dims}
         region goal = box {}
         init [{zeros}]
         spec F[0, {deadline}] goal",
        bounds.join(" x ")
    )
}

/// The answer's proof, checked by the independent verifier: the run report
/// for REALIZABLE, the certificate for UNREALIZABLE.
fn proof_holds(p: &spec::Problem) -> Verdict {
    let checked = check(p, &DecideOptions::default());
    let (answer, run) = (checked.verdict, checked.run);
    match answer.verdict() {
        Verdict::Realizable => {
            let run = run.expect("a timed task's answer comes with its run");
            let report = chainsynth::report::run_report(p, &run, Model::Euler);
            match verify_run_report(p, &report).expect("the rows are well formed") {
                RunCheck::Valid(c) => assert!(c.deadlines.iter().all(|d| d.holds)),
                RunCheck::Invalid(why) => panic!("REALIZABLE run does not verify: {why:?}"),
            }
        }
        Verdict::Unrealizable => {
            let cert = Certificate::new(p, &answer);
            assert_eq!(
                verify_certificate(p, &cert),
                CertificateCheck::Valid,
                "{}",
                spec::print(p)
            );
        }
        Verdict::Unknown => {}
    }
    answer.verdict()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Below the bound the answer is UNREALIZABLE, proven; well above it
    /// (obstacle-free, so a run exists) it is never UNREALIZABLE, and a
    /// REALIZABLE answer's run meets the deadline.
    #[test]
    fn answers_agree_with_the_physical_bound(
        dims in 1usize..=2,
        order in 1u32..=3,
        corner in prop::collection::vec(-12.0f64..12.0, 2),
        width in prop::collection::vec(0.0f64..3.0, 2),
        factor in prop::sample::select(vec![0.5, 0.8, 0.97, 1.03, 1.5, 3.0, 6.0]),
    ) {
        let goal: Vec<(f64, f64)> = (0..dims).map(|j| (corner[j], corner[j] + width[j])).collect();
        let bound = earliest_bound(&vec![0.0; dims], &goal, 1.0, order);
        prop_assume!(bound > 0.5);
        let deadline = (bound * factor * 1000.0).round() / 1000.0;
        let p = parse(&world(dims, order, &goal, deadline));
        let verdict = proof_holds(&p);
        if deadline < bound * 0.999 {
            prop_assert_eq!(verdict, Verdict::Unrealizable, "deadline {} below the bound {}", deadline, bound);
        }
        if deadline > bound * 1.001 {
            prop_assert_ne!(verdict, Verdict::Unrealizable, "deadline {} above the bound {}", deadline, bound);
        }
    }
}

#[test]
fn generous_deadlines_are_met_and_short_ones_refuted() {
    // 1-D, order 2: the goal 8 away is reached no sooner than 4 s.
    let goal = [(8.0, 9.0)];
    assert_eq!(earliest_bound(&[0.0], &goal, 1.0, 2), 4.0);
    assert_eq!(
        proof_holds(&parse(&world(1, 2, &goal, 3.9))),
        Verdict::Unrealizable
    );
    assert_eq!(
        proof_holds(&parse(&world(1, 2, &goal, 30.0))),
        Verdict::Realizable
    );
}

#[test]
fn a_wall_inside_the_reach_box_refutes_what_distance_alone_does_not() {
    // The goal is 3 away (reachable by 2.45 s in open space), but the wall
    // closes it off within the box reachable by 4 s; around the wall is
    // farther than that box.
    let p = parse(
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }
         workspace box [-20, 20]^2
         region goal = box [3, 4] x [-1, 1]
         obstacle wall = box [2, 2.5] x [-9, 9]
         init [0, 0]
         spec F[0, 4] goal",
    );
    assert_eq!(
        earliest_bound(&[0.0, 0.0], &[(3.0, 4.0), (-1.0, 1.0)], 1.0, 2),
        6f64.sqrt()
    );
    assert_eq!(proof_holds(&p), Verdict::Unrealizable);
    let answer = check(&p, &DecideOptions::default()).verdict;
    let cert = Certificate::new(&p, &answer);
    assert!(matches!(
        cert.refutation,
        Some(Refutation::DeadlineUnreachable { .. })
    ));
}

#[test]
fn the_untimed_part_refutes_the_whole_task() {
    let p = parse(
        "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }
         workspace box [-10, 10]^2
         region goal = box [3, 4]^2
         region far = box [8, 9]^2
         obstacle cage = box [7, 10] x [7, 10]
         init [0, 0]
         spec G F far & F[0, 100] goal",
    );
    assert_eq!(proof_holds(&p), Verdict::Unrealizable);
}

#[test]
fn tampered_deadline_certificates_fail() {
    let p = parse(&world(2, 2, &[(8.0, 9.0), (-1.0, 1.0)], 3.0));
    let answer = check(&p, &DecideOptions::default()).verdict;
    let cert = Certificate::new(&p, &answer);
    assert_eq!(verify_certificate(&p, &cert), CertificateCheck::Valid);
    let tamper = |f: &dyn Fn(&mut Refutation)| {
        let mut c = cert.clone();
        f(c.refutation.as_mut().unwrap());
        verify_certificate(&p, &c)
    };
    // A reach box too small to hold what is reachable by 3 s.
    let shrunk = tamper(&|r| {
        if let Refutation::DeadlineUnreachable { reach, .. } = r {
            reach.hi[0] = 4.0;
        }
    });
    assert!(matches!(shrunk, CertificateCheck::Invalid(_)), "{shrunk:?}");
    // The right box, for an earlier time than the conjunct needs.
    let early = tamper(&|r| {
        if let Refutation::DeadlineUnreachable { by, .. } = r {
            *by = 2.0;
        }
    });
    assert!(matches!(early, CertificateCheck::Invalid(_)), "{early:?}");
    // The same certificate for a generous deadline, where the goal is reachable.
    let later = parse(&world(2, 2, &[(8.0, 9.0), (-1.0, 1.0)], 30.0));
    let mut moved = cert.clone();
    moved.formula = later.task();
    assert!(matches!(
        verify_certificate(&later, &moved),
        CertificateCheck::Invalid(_)
    ));
    // A lasso is no proof of a timed task.
    let easy = parse(&world(1, 2, &[(8.0, 9.0)], 30.0));
    let untimed = spec::Problem {
        timed: vec![],
        ..easy.clone()
    };
    let (lasso, _) = chainsynth::product::decide(&untimed, &DecideOptions::default());
    let mut claim = Certificate::new(&untimed, &lasso);
    claim.formula = easy.task();
    assert!(matches!(
        verify_certificate(&easy, &claim),
        CertificateCheck::Invalid(_)
    ));
}

/// A 1-D order-1 trajectory at unit speed from 0: position k dt at sample k.
fn ramp(samples: usize, dt: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let states = (0..samples).map(|k| vec![k as f64 * dt]).collect();
    let inputs = (0..samples).map(|_| vec![1.0]).collect();
    (states, inputs)
}

#[test]
fn deadlines_are_read_from_the_trajectory_itself() {
    let dt = 0.5;
    let (states, inputs) = ramp(21, dt); // 0 to 10 over 10 s
    let deadlines = |task: &str| -> Vec<bool> {
        let p = parse(&format!(
            "system {{ dims 1 order 1 input box [-1, 1] period {dt} }}
             workspace box [-20, 20]
             region goal = box [3, 4]
             region zone = box [6, 20]
             init [0]
             spec {task}"
        ));
        let c = verify_trajectory(&p, &states, &inputs, dt, Stepping::Euler, &[]);
        assert!(c.violations.is_empty(), "{:?}", c.violations);
        c.deadlines.iter().map(|d| d.holds).collect()
    };
    // The goal is entered at 3 s and left after 4 s.
    assert_eq!(deadlines("F[0, 3] goal"), [true]);
    assert_eq!(deadlines("F[0, 2.9] goal"), [false]);
    assert_eq!(deadlines("F[4.5, 9] goal"), [false]);
    assert_eq!(deadlines("G[3, 4] goal"), [true]);
    assert_eq!(deadlines("G[2.9, 4] goal"), [false]);
    // The zone is entered at 6 s: a segment that reaches it does not count
    // as outside it.
    assert_eq!(deadlines("G[0, 5.5] !zone"), [true]);
    assert_eq!(deadlines("G[0, 6] !zone"), [false]);
    assert_eq!(deadlines("!F[0, 5.5] zone"), [true]);
    // Until: !zone holds until the goal is reached in the window.
    assert_eq!(deadlines("!zone U[0, 5] goal"), [true]);
    assert_eq!(deadlines("goal U[0, 5] zone"), [false]);
    // Past the end of the trajectory nothing is claimed.
    assert_eq!(deadlines("G[0, 11] !(goal & zone)"), [false]);
}

#[test]
fn timed_tasks_print_and_parse_back() {
    let p = parse(
        "system { dims 1 order 1 input box [-1, 1] period 0.5 }
         workspace box [-20, 20]
         region a = box [3, 4]
         region b = box [6, 20]
         init [0]
         spec (G F a | G F b) & F[0, 3] a & !F[1, 2] (a | b) & a U[0.5, 9] !b",
    );
    assert_eq!(p.timed.len(), 3);
    assert_eq!(
        p.task(),
        "(G F a | G F b) & F[0, 3] a & G[1, 2] !(a | b) & a U[0.5, 9] !b"
    );
    assert_eq!(parse(&spec::print(&p)), p);
    // Timed operators have no automaton.
    let e = chainsynth::ltl::parse_named("f", "F[0, 3] a").unwrap_err();
    assert_eq!(
        e.errors[0].kind,
        chainsynth::syntax::SpecErrorKind::TimedUnsupported
    );
}
