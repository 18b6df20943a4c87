//! Pictures: the run plot and the campaign plots name what they draw, scale
//! (a viewBox), and pick their projections as documented.

use chainsynth::report::{picture_on, PictureError};
use chainsynth::spec;
use chainsynth::synth::{synthesize, SynthOptions};

fn run_of(path: &str) -> (spec::Problem, chainsynth::synth::Run) {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&file).unwrap();
    let p = spec::parse(path, &text).unwrap_or_else(|e| panic!("{}", e.render_plain()));
    let run = synthesize(&p, &SynthOptions::default());
    assert!(run.verified(), "{}", run.reason);
    (p, run)
}

/// The text of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            Some(body.trim().replace("&apos;", "'").replace("&amp;", "&"))
        })
        .collect()
}

#[test]
fn a_2d_run_plot_has_axes_a_legend_and_every_region_named() {
    let (p, run) = run_of("specs/surveillance-2d.spec");
    let svg = picture_on(&p, &run, "surveillance-2d.spec", None).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("viewBox=\"0 0 "));
    let words = texts(&svg);
    for expected in [
        "surveillance-2d.spec: REALIZABLE",
        "y2 against y1",
        "y1 (workspace units)",
        "time t (s)",
        "cells of the witness",
        "obstacle",
        "planned path",
        "simulated trajectory",
        "start",
        "end",
        "u1",
        "u2",
        "y1'",
    ] {
        assert!(
            words.iter().any(|w| w == expected),
            "no `{expected}` in {words:?}"
        );
    }
    for name in p.regions.iter().chain(&p.obstacles).map(|r| &r.name) {
        assert!(words.iter().any(|w| w == name), "{name} is not labelled");
    }
    // Tick numbers in workspace units along both axes.
    assert!(words.iter().any(|w| w == "-10.0") && words.iter().any(|w| w == "10.0"));
}

#[test]
fn a_3d_run_shows_three_projections_unless_axes_are_given() {
    let (p, run) = run_of("specs/surveillance-3d.spec");
    let words = texts(&picture_on(&p, &run, "3d", None).unwrap());
    for caption in ["y2 against y1", "y3 against y1", "y3 against y2"] {
        assert!(words.iter().any(|w| w == caption), "no {caption}");
    }
    let words = texts(&picture_on(&p, &run, "3d", Some((3, 1))).unwrap());
    assert!(words.iter().any(|w| w == "y1 against y3"));
    assert!(!words.iter().any(|w| w == "y2 against y1"));
    assert!(matches!(
        picture_on(&p, &run, "3d", Some((1, 4))),
        Err(PictureError::Axes(1, 4, 3))
    ));
    assert!(matches!(
        picture_on(&p, &run, "3d", Some((2, 2))),
        Err(PictureError::Axes(2, 2, 3))
    ));
}

#[test]
fn a_1d_run_is_drawn_as_position_against_time() {
    let (p, run) = run_of("specs/surveillance-1d.spec");
    let words = texts(&picture_on(&p, &run, "1d", None).unwrap());
    assert!(words
        .iter()
        .any(|w| w.starts_with("position y1 against time")));
    assert!(words.iter().any(|w| w == "y1 (workspace units)"));
}

#[test]
fn campaign_plots_mark_outcomes_and_label_every_axis() {
    use chainsynth::trials::TrialSummary;
    let trial = |index, realizable, satisfied, score| TrialSummary {
        index,
        realizable,
        satisfied,
        dims: 2,
        order: 2,
        goals: 3,
        obstacles: 1,
        decision_time: 1e-4,
        cycle_time: None,
        score,
    };
    let rows = vec![
        trial(0, true, true, 4e4),
        trial(1, true, false, -1.0),
        trial(2, false, false, 0.0),
    ];
    let plots = chainsynth::report::campaign_plots(&[("chainsynth", rows)]).unwrap();
    assert_eq!(plots.len(), 4);
    for (name, svg) in &plots {
        let words = texts(svg);
        assert!(svg.contains("viewBox"), "{name}");
        if name == "score.svg" {
            assert!(
                words.iter().any(|w| w == "chainsynth (1 at -1, 1 at 0)"),
                "{words:?}"
            );
            assert!(words.iter().any(|w| w.starts_with("total score (")));
        } else {
            assert!(
                words.iter().any(|w| w == "decision time (s, log scale)"),
                "{name}"
            );
            for outcome in [
                "chainsynth: met",
                "chainsynth: failed (-1)",
                "chainsynth: not declared realizable (0)",
            ] {
                assert!(words.iter().any(|w| w == outcome), "{name}: no {outcome}");
            }
        }
    }
}
