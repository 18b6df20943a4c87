//! Worlds of convex polygons in the plane: rotated rectangles, triangles,
//! random convex polygons, thin rotated walls whose pieces leave gaps of
//! 1e-2 or touch exactly, goals partly covered, starts on edges. Every
//! decided answer is compared with verify's brute force on the whole line
//! arrangement (a different construction from the producer's slabs), its
//! certificate must verify, and every realizable answer's run must pass the
//! check of samples and segments against the polygons.

use chainsynth::certificate::{Certificate, Verdict};
use chainsynth::geometry::{BoxRegion, Polytope, Shape};
use chainsynth::product::{decide, decide_by_refinement, DecideOptions};
use chainsynth::spec::{self, Problem};
use chainsynth::synth::{synthesize, SynthOptions};
use chainsynth::verify::{plane_realizable, verify_certificate, CertificateCheck};
use proptest::prelude::*;

mod common;
use common::{checked_after_round_trip, run_fault};

fn parse(src: &str) -> Problem {
    spec::parse("polygons.spec", src).unwrap_or_else(|e| panic!("{}\n{src}", e.render_plain()))
}

/// `polytope { ... }` with one row per edge of the counter-clockwise polygon.
fn polygon(corners: &[(f64, f64)]) -> String {
    let n = corners.len();
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            let normal = (b.1 - a.1, a.0 - b.0);
            format!(
                "[{}, {}] <= {}",
                normal.0,
                normal.1,
                normal.0 * a.0 + normal.1 * a.1
            )
        })
        .collect();
    format!("polytope {{ {} }}", rows.join("; "))
}

fn rectangle(centre: (f64, f64), half: (f64, f64), angle: f64) -> Vec<(f64, f64)> {
    let (s, c) = angle.sin_cos();
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(sx, sy)| {
            let (x, y) = (sx * half.0, sy * half.1);
            (centre.0 + c * x - s * y, centre.1 + s * x + c * y)
        })
        .collect()
}

/// A wall along direction `angle` through `centre`, cut in two at its middle:
/// each piece is a strip between two parallel lines, cut by a line across.
/// The second piece's cut is the first's row negated (the same line), moved
/// by `gap`.
fn split_wall(centre: (f64, f64), angle: f64, width: f64, gap: f64) -> [String; 2] {
    let (s, c) = angle.sin_cos();
    let (n, t) = ((-s, c), (c, s));
    let at = |d: (f64, f64)| d.0 * centre.0 + d.1 * centre.1;
    let (low, high, cut) = (at(n) - width / 2.0, at(n) + width / 2.0, at(t));
    let strip = format!(
        "[{}, {}] <= {high}; [{}, {}] <= {}",
        n.0, n.1, -n.0, -n.1, -low
    );
    [
        format!(
            "polytope {{ {strip}; [{}, {}] <= {cut}; [{}, {}] <= {} }}",
            t.0,
            t.1,
            -t.0,
            -t.1,
            40.0 - cut
        ),
        format!(
            "polytope {{ {strip}; [{}, {}] <= {}; [{}, {}] <= {} }}",
            -t.0,
            -t.1,
            -(cut + gap),
            t.0,
            t.1,
            cut + 40.0
        ),
    ]
}

#[derive(Clone, Debug)]
enum Piece {
    Box((f64, f64), (f64, f64)),
    Rectangle((f64, f64), (f64, f64), f64),
    Triangle([(f64, f64); 3]),
    Polygon((f64, f64), f64, Vec<f64>),
}

impl Piece {
    fn text(&self) -> String {
        match self {
            Piece::Box(c, h) => format!(
                "box [{}, {}] x [{}, {}]",
                c.0 - h.0,
                c.0 + h.0,
                c.1 - h.1,
                c.1 + h.1
            ),
            Piece::Rectangle(c, h, a) => polygon(&rectangle(*c, *h, *a)),
            Piece::Triangle(p) => {
                let turn =
                    (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[1].1 - p[0].1) * (p[2].0 - p[0].0);
                if turn > 0.0 {
                    polygon(p)
                } else {
                    polygon(&[p[0], p[2], p[1]])
                }
            }
            Piece::Polygon(c, r, angles) => {
                let mut a = angles.clone();
                a.sort_by(f64::total_cmp);
                a.dedup();
                let corners: Vec<(f64, f64)> = a
                    .iter()
                    .map(|t| (c.0 + r * t.cos(), c.1 + r * t.sin()))
                    .collect();
                polygon(&corners)
            }
        }
    }
}

fn point() -> impl Strategy<Value = (f64, f64)> {
    (-9.0..9.0f64, -9.0..9.0f64)
}

fn piece() -> impl Strategy<Value = Piece> {
    prop_oneof![
        (point(), (0.3..4.0f64, 0.3..4.0f64)).prop_map(|(c, h)| Piece::Box(c, h)),
        (point(), (0.05..4.0f64, 0.3..5.0f64), 0.0..3.2f64)
            .prop_map(|(c, h, a)| Piece::Rectangle(c, h, a)),
        (point(), point(), point()).prop_map(|(a, b, c)| Piece::Triangle([a, b, c])),
        (
            point(),
            0.5..4.0f64,
            prop::collection::vec(0.0..std::f64::consts::TAU, 3..7)
        )
            .prop_map(|(c, r, a)| Piece::Polygon(c, r, a)),
    ]
}

const FORMULAS: [&str; 9] = [
    "G F a & G F b",
    "F a & G !b",
    "!a U b",
    "G (a -> F b) & F a",
    "F G a",
    "F (a & F b)",
    "G !a & F b",
    "a U (b | F c)",
    "G F a & F G b",
];

#[derive(Clone, Debug)]
struct World {
    goals: Vec<Piece>,
    obstacles: Vec<Piece>,
    walls: Vec<((f64, f64), f64, f64)>,
    start: (f64, f64),
    start_on_edge: bool,
    formula: usize,
}

fn world() -> impl Strategy<Value = World> {
    (
        prop::collection::vec(piece(), 3),
        prop::collection::vec(piece(), 0..5),
        prop::collection::vec(
            (
                point(),
                0.0..3.2f64,
                prop::sample::select(vec![0.0, 1e-2, 0.5]),
            ),
            0..3,
        ),
        point(),
        any::<bool>(),
        0..FORMULAS.len(),
    )
        .prop_map(
            |(goals, obstacles, walls, start, start_on_edge, formula)| World {
                goals,
                obstacles,
                walls,
                start,
                start_on_edge,
                formula,
            },
        )
}

impl World {
    fn spec(&self) -> String {
        let mut text = String::from(
            "system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }\nworkspace box [-10, 10]^2\n",
        );
        for (name, g) in ["a", "b", "c"].iter().zip(&self.goals) {
            text.push_str(&format!("region {name} = {}\n", g.text()));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            text.push_str(&format!("obstacle o{k} = {}\n", o.text()));
        }
        for (k, &(c, angle, gap)) in self.walls.iter().enumerate() {
            let [w1, w2] = split_wall(c, angle, 0.2, gap);
            text.push_str(&format!("obstacle w{k}a = {w1}\nobstacle w{k}b = {w2}\n"));
        }
        // On an edge: the bottom edge of the first axis box, or of Y.
        let start = match (self.start_on_edge, self.obstacles.first()) {
            (true, Some(Piece::Box(c, h))) => (self.start.0.clamp(c.0 - h.0, c.0 + h.0), c.1 - h.1),
            (true, _) => (self.start.0, -10.0),
            _ => self.start,
        };
        text.push_str(&format!(
            "init [{}, {}]\nspec {}\n",
            start.0, start.1, FORMULAS[self.formula]
        ));
        text
    }
}

fn certificate_holds(p: &Problem) -> (Verdict, CertificateCheck) {
    let (verdict, _) = decide(p, &DecideOptions::default());
    (verdict.verdict(), checked_after_round_trip(p, &verdict))
}

/// Asserts that `p` is proven realizable, with a valid certificate and a
/// verified run.
fn realizable_with_a_verified_run(p: &Problem) {
    let (verdict, check) = certificate_holds(p);
    assert_eq!(
        (verdict, &check),
        (Verdict::Realizable, &CertificateCheck::Valid)
    );
    let run = synthesize(p, &SynthOptions::default());
    assert!(run.verified(), "{:?}", run.failure);
}

/// The world extruded along a third axis over [-10, 10]: every shape spans
/// the whole height, so the prism's answer is the plane world's.
fn prism(p: &Problem) -> Problem {
    let lift = |s: &Shape| match s {
        Shape::Box(b) => Shape::Box(BoxRegion::new(
            vec![b.lo[0], b.lo[1], -10.0],
            vec![b.hi[0], b.hi[1], 10.0],
        )),
        Shape::Polytope(q) => {
            let mut h: Vec<Vec<f64>> = q.h.iter().map(|r| vec![r[0], r[1], 0.0]).collect();
            let mut k = q.k.clone();
            h.extend([vec![0.0, 0.0, 1.0], vec![0.0, 0.0, -1.0]]);
            k.extend([10.0, 10.0]);
            Shape::Polytope(Polytope { h, k })
        }
    };
    let lift_all = |regions: &[spec::Region]| -> Vec<spec::Region> {
        regions
            .iter()
            .map(|r| spec::Region {
                shape: lift(&r.shape),
                ..r.clone()
            })
            .collect()
    };
    let mut init = Vec::new();
    for derivative in p.init.chunks(2) {
        init.extend([derivative[0], derivative[1], 0.0]);
    }
    Problem {
        dims: 3,
        input: Shape::Box(BoxRegion::new(vec![-1.0; 3], vec![1.0; 3])),
        workspace: lift(&p.workspace),
        regions: lift_all(&p.regions),
        obstacles: lift_all(&p.obstacles),
        init,
        ..p.clone()
    }
}

/// Boxes the refinement may use in these tests (UNKNOWN beyond).
const REFINE_CELLS: usize = 12_000;

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("REFINE_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(16), ..ProptestConfig::default() })]

    /// The refinement is a second, sound procedure: in the plane and in the
    /// world's prism it may leave a world undecided, but what it decides
    /// agrees with the arrangement, its certificate holds, and the prism's
    /// runs (synthesized from it) verify.
    #[test]
    fn the_refinement_agrees_with_the_arrangement_in_the_plane_and_in_prisms(w in world()) {
        let p = parse(&w.spec());
        let oracle = plane_realizable(&p).expect("the arrangement is small");
        let options = DecideOptions { max_cells: REFINE_CELLS, ..DecideOptions::default() };
        for q in [p.clone(), prism(&p)] {
            let (answer, _) = decide_by_refinement(&q, &options);
            let verdict = answer.verdict();
            if verdict == Verdict::Unknown {
                continue;
            }
            prop_assert_eq!(oracle, verdict == Verdict::Realizable, "{}D: {}", q.dims, w.spec());
            prop_assert_eq!(checked_after_round_trip(&q, &answer), CertificateCheck::Valid, "{}D: {}", q.dims, w.spec());
            if q.dims == 3 && verdict == Verdict::Realizable {
                let fault = run_fault(&q, REFINE_CELLS);
                prop_assert!(fault.is_none(), "{:?}\n{}", fault, w.spec());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("POLYGON_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(48), ..ProptestConfig::default() })]

    #[test]
    fn answers_agree_with_the_arrangement_and_their_proofs_hold(w in world()) {
        let p = parse(&w.spec());
        let (verdict, check) = certificate_holds(&p);
        prop_assert_ne!(verdict, Verdict::Unknown, "undecided: {}", w.spec());
        prop_assert_eq!(&check, &CertificateCheck::Valid, "{}", w.spec());
        let oracle = plane_realizable(&p).expect("the arrangement is small");
        prop_assert_eq!(oracle, verdict == Verdict::Realizable, "{}", w.spec());
        if verdict == Verdict::Realizable {
            let fault = run_fault(&p, DecideOptions::default().max_cells);
            prop_assert!(fault.is_none(), "{:?}\n{}", fault, w.spec());
        }
    }
}

#[test]
fn touching_wall_pieces_block_and_a_gap_of_a_hundredth_lets_through() {
    for (gap, expected) in [(0.0, Verdict::Unrealizable), (1e-2, Verdict::Realizable)] {
        // A wall across Y at 30 degrees, cut in two near the middle.
        let [west, east] = split_wall((0.0, 0.0), 0.5235987755982988, 0.2, gap);
        let p = parse(&format!(
            "system {{ dims 2  order 2  input box [-1, 1]^2  period 0.05 }}
             workspace box [-10, 10]^2
             region near = box [-9, -8] x [8, 9]
             region far = box [8, 9] x [-9, -8]
             obstacle west = {west}
             obstacle east = {east}
             init [-8.5, 5]
             spec G F near & G F far"
        ));
        let (verdict, check) = certificate_holds(&p);
        assert_eq!(
            (verdict, &check),
            (expected, &CertificateCheck::Valid),
            "gap {gap}"
        );
        assert_eq!(plane_realizable(&p), Some(expected == Verdict::Realizable));
    }
}

#[test]
fn a_zero_width_goal_on_a_slanted_seam_is_decided_and_a_start_on_an_edge_is_free() {
    // Two triangles share the diagonal of the square [0, 4]^2; the goal is a
    // piece of the diagonal from x = lo to x = hi, and the start lies on Y's edge.
    let between_triangles = |lo: f64, hi: f64| {
        parse(&format!(
            "system {{ dims 2  order 1  input box [-1, 1]^2  period 0.05 }}
             workspace box [-10, 10]^2
             region goal = polytope {{ [1, -1] <= 0; [-1, 1] <= 0; [1, 0] <= {hi}; [-1, 0] <= {} }}
             obstacle lower = polytope {{ [-1, 1] <= 0; [0, -1] <= 0; [1, 0] <= 4 }}
             obstacle upper = polytope {{ [1, -1] <= 0; [-1, 0] <= 0; [0, 1] <= 4 }}
             init [-10, 0]
             spec F goal",
            -lo
        ))
    };
    // On the seam, so inside both closed obstacles.
    let (verdict, check) = certificate_holds(&between_triangles(1.0, 3.0));
    assert_eq!(
        (verdict, &check),
        (Verdict::Unrealizable, &CertificateCheck::Valid)
    );
    // Beyond the seam's end, touching the obstacles' corner only.
    realizable_with_a_verified_run(&between_triangles(4.0, 6.0));
}

#[test]
fn a_tampered_plane_witness_is_invalid() {
    let p = parse(&std::fs::read_to_string("specs/polytope-obstacle.spec").unwrap());
    let (verdict, _) = decide(&p, &DecideOptions::default());
    let cert = Certificate::new(&p, &verdict);
    assert_eq!(verify_certificate(&p, &cert), CertificateCheck::Valid);
    // Moving a vertex into the ramp, starting elsewhere, and a malformed number.
    let mut into_ramp = cert.clone();
    let lasso = into_ramp.witness.as_mut().unwrap().plane.as_mut().unwrap();
    let cell = lasso
        .prefix
        .iter_mut()
        .chain(lasso.cycle.iter_mut())
        .find(|c| c.vertices.len() == 4)
        .unwrap();
    cell.vertices[1] = ["1".into(), "1".into()];
    assert!(matches!(
        verify_certificate(&p, &into_ramp),
        CertificateCheck::Invalid(_)
    ));
    let mut elsewhere = cert.clone();
    let lasso = elsewhere.witness.as_mut().unwrap().plane.as_mut().unwrap();
    // The goal's own cell, far from the start.
    let goal = lasso
        .cycle
        .iter()
        .find(|c| c.vertices.contains(&["7".to_string(), "7".to_string()]))
        .unwrap()
        .clone();
    lasso.prefix = vec![goal];
    assert!(matches!(
        verify_certificate(&p, &elsewhere),
        CertificateCheck::Invalid(_)
    ));
    let mut garbled = cert;
    garbled
        .witness
        .as_mut()
        .unwrap()
        .plane
        .as_mut()
        .unwrap()
        .prefix[0]
        .vertices[0][0] = "1/0x".into();
    assert!(matches!(
        verify_certificate(&p, &garbled),
        CertificateCheck::Invalid(_)
    ));
}

#[test]
fn a_start_on_a_slanted_edge_is_inside_the_closed_obstacle_and_one_ulp_off_is_free() {
    let world = |y: &str| {
        parse(&format!(
            "system {{ dims 2  order 1  input box [-1, 1]^2  period 0.05 }}
             workspace box [-10, 10]^2
             region g = box [5, 6]^2
             obstacle decoy = box [-9, -8]^2
             obstacle diamond = polytope {{ [1, 1] <= 1; [-1, 1] <= 1; [1, -1] <= 1; [-1, -1] <= 1 }}
             init [0.5, {y}]
             spec F g"
        ))
    };
    let on_edge = world("0.5");
    let (verdict, check) = certificate_holds(&on_edge);
    assert_eq!(
        (verdict, &check),
        (Verdict::Unrealizable, &CertificateCheck::Valid)
    );
    let (answer, _) = decide(&on_edge, &DecideOptions::default());
    assert_eq!(
        chainsynth::product::reason(&answer, &on_edge),
        "the start lies inside diamond"
    );
    let off_edge = world("0.5000000000000001");
    let (verdict, check) = certificate_holds(&off_edge);
    assert_eq!(
        (verdict, &check),
        (Verdict::Realizable, &CertificateCheck::Valid)
    );
}

#[test]
fn a_diamond_workspace_with_a_point_goal_and_an_empty_obstacle() {
    // Y is a square turned by 45 degrees; `p` is the single point (3, 2);
    // `empty` has no point at all and `outside` lies beyond Y.
    let p = parse(
        "system { dims 2  order 1  input box [-1, 1]^2  period 0.05 }
         workspace polytope { [1, 1] <= 10; [-1, 1] <= 10; [1, -1] <= 10; [-1, -1] <= 10 }
         region p = polytope { [1, 0] <= 3; [-1, 0] <= -3; [0, 1] <= 2; [0, -1] <= -2; [1, 1] <= 5 }
         region half = polytope { [1, 1] <= -5; [1, 0] <= 100; [0, 1] <= 100 }
         obstacle tri = polytope { [1, 0] <= 2; [0, 1] <= 2; [-1, -1] <= -3 }
         obstacle empty = polytope { [1, 0] <= 0; [-1, 0] <= -1; [0, 1] <= 1 }
         obstacle outside = polytope { [1, 0] <= 30; [-1, 0] <= -20; [0, 1] <= 1; [0, -1] <= 1 }
         init [0, 0]
         spec G F p & G F half",
    );
    realizable_with_a_verified_run(&p);
    // The point goal moved into the triangle cannot be visited.
    let covered = parse(
        "system { dims 2  order 1  input box [-1, 1]^2  period 0.05 }
         workspace polytope { [1, 1] <= 10; [-1, 1] <= 10; [1, -1] <= 10; [-1, -1] <= 10 }
         region p = polytope { [1, 0] <= 1.5; [-1, 0] <= -1.5; [0, 1] <= 1.5; [0, -1] <= -1.5 }
         obstacle tri = polytope { [1, 0] <= 2; [0, 1] <= 2; [-1, -1] <= -3 }
         init [0, 0]
         spec F p",
    );
    let (verdict, check) = certificate_holds(&covered);
    assert_eq!(
        (verdict, &check),
        (Verdict::Unrealizable, &CertificateCheck::Valid)
    );
}
