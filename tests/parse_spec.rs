//! Spec files and benchmark instances: every shipped example parses and gets
//! the answer its header states, printing is canonical (`parse(print(p)) == p`,
//! also on random problems), and every shared instance loads.

mod common;

use chainsynth::geometry::{BoxRegion, Polytope, Shape};
use chainsynth::ltl::Formula;
use chainsynth::product::{DecideOptions, Realizability};
use chainsynth::spec::{self, Problem, Region};
use proptest::prelude::*;

fn specs() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

#[test]
fn shipped_specs_parse_and_get_their_stated_answers() {
    let files = specs();
    assert!(files.len() >= 12);
    for f in files {
        let src = std::fs::read_to_string(&f).unwrap();
        let p = spec::parse(&f.display().to_string(), &src)
            .unwrap_or_else(|e| panic!("{}", e.render_plain()));
        let expected = src
            .lines()
            .find_map(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} has no `# expect:` line", f.display()));
        let verdict = chainsynth::synth::check(&p, &DecideOptions::default()).verdict;
        let got = match verdict {
            Realizability::Realizable(_) => "REALIZABLE",
            Realizability::Unrealizable(_) => "UNREALIZABLE",
            Realizability::Unknown(_) => "UNKNOWN",
        };
        assert_eq!(got, expected.trim(), "{}", f.display());
        assert_eq!(
            spec::parse("again", &spec::print(&p)).unwrap(),
            p,
            "{}",
            f.display()
        );
    }
}

#[test]
fn every_vendored_instance_loads_and_prints_as_a_spec() {
    assert!(instances_load_and_print(&common::data()) == 112 + 14);
}

#[test]
#[ignore = "needs the full data set: CHAINSYNTH_SHARED=DIR cargo test -- --ignored"]
fn every_instance_loads_and_prints_as_a_spec_on_shared_data() {
    let root = common::shared();
    assert!(instances_load_and_print(&root) == 328 + 14);
}

/// Loads every instance under `root/instances`, checks that it prints as a
/// spec that parses back equal; returns how many there were.
fn instances_load_and_print(root: &std::path::Path) -> usize {
    let root = root.join("instances");
    let mut loaded = 0;
    for set in std::fs::read_dir(&root).unwrap() {
        let set = set.unwrap().path();
        if !set.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&set).unwrap() {
            let file = file.unwrap().path();
            if file.extension().is_none_or(|e| e != "json") {
                continue;
            }
            let src = std::fs::read_to_string(&file).unwrap();
            let p = spec::from_json(&file.display().to_string(), &src)
                .unwrap_or_else(|e| panic!("{}", e.render_plain()));
            assert_eq!(p.init.len(), p.dims * p.order);
            assert_eq!(
                spec::parse("printed", &spec::print(&p)).unwrap(),
                p,
                "{}",
                file.display()
            );
            assert_eq!(
                spec::from_json("written", &spec::to_json(&p)).unwrap(),
                p,
                "{}",
                file.display()
            );
            loaded += 1;
        }
    }
    loaded
}

#[test]
fn a_megabyte_spec_parses() {
    let header = "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\nworkspace box [-10, 10]^2\ninit [0, 0]\n";
    let (mut src, k) = common::many_regions(header, "goal_", 1_000_000);
    let goals: Vec<String> = (0..k).map(|i| format!("G F goal_{i}")).collect();
    src.push_str(&format!("spec {}\n", goals.join(" & ")));
    let p = spec::parse("big.spec", &src).unwrap();
    assert_eq!(p.regions.len(), k);
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-20i32..20).prop_map(|v| v as f64 / 4.0),
        -1e6f64..1e6,
        Just(0.1),
        Just(-0.0)
    ]
}

fn shape(d: usize) -> impl Strategy<Value = Shape> {
    let boxed = proptest::collection::vec((number(), number()), d).prop_map(|v| {
        Shape::Box(BoxRegion::new(
            v.iter().map(|p| p.0.min(p.1)).collect(),
            v.iter().map(|p| p.0.max(p.1)).collect(),
        ))
    });
    let slanted = proptest::collection::vec(
        (proptest::collection::vec(number(), d), number()),
        d + 1..d + 3,
    )
    .prop_map(|rows| {
        Shape::from_polytope(Polytope {
            h: rows.iter().map(|r| r.0.clone()).collect(),
            k: rows.iter().map(|r| r.1).collect(),
        })
    });
    let slanted = slanted.prop_filter(
        "rows that read as an empty box",
        |s| !matches!(s, Shape::Box(b) if b.is_empty()),
    );
    prop_oneof![4 => boxed, 1 => slanted]
}

fn problem() -> impl Strategy<Value = Problem> {
    (1usize..=4, 1usize..=4).prop_flat_map(|(d, r)| {
        (
            shape(d),
            shape(d),
            proptest::collection::vec((shape(d), any::<bool>()), 0..5),
            proptest::collection::vec(number(), d * r),
            proptest::option::of(0.001f64..1.0),
        )
            .prop_flat_map(move |(input, workspace, boxes, init, period)| {
                let names: Vec<String> = (0..boxes.len()).map(|k| format!("r{k}")).collect();
                let formula = if names.is_empty() {
                    Just(Formula::True).boxed()
                } else {
                    common::formula_over(names, 20).boxed()
                };
                (Just((input, workspace, boxes, init, period)), formula)
            })
            .prop_map(move |((input, workspace, boxes, init, period), formula)| {
                let mut regions = Vec::new();
                let mut obstacles = Vec::new();
                for (k, (shape, obstacle)) in boxes.into_iter().enumerate() {
                    let r = Region {
                        name: format!("r{k}"),
                        shape,
                    };
                    if obstacle {
                        obstacles.push(r)
                    } else {
                        regions.push(r)
                    }
                }
                Problem {
                    dims: d,
                    order: r,
                    input,
                    period,
                    workspace,
                    regions,
                    obstacles,
                    init,
                    formula,
                    timed: vec![],
                }
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, .. ProptestConfig::default() })]

    /// The canonical printer and the parser are inverse on random problems.
    #[test]
    fn print_then_parse_is_the_identity(p in problem()) {
        let text = spec::print(&p);
        let back = spec::parse("printed", &text).map_err(|e| TestCaseError::fail(format!("{}\n{text}", e.render_plain())))?;
        prop_assert_eq!(back, p, "{}", text);
    }
}
