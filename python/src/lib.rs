//! The native half of the Python package: each function takes text and
//! returns text (JSON or HOA), so that the Python half owns the objects and
//! this half owns no Python types beyond strings and errors.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use chainsynth::product::DecideOptions;
use chainsynth::spec::{self, Format, Problem};

/// Parses a spec file or a version-0 JSON instance; bad input raises
/// ValueError carrying the located diagnostic the command line prints.
fn problem(name: &str, text: &str, formula: Option<&str>) -> PyResult<Problem> {
    let format = if text.trim_start().starts_with('{') {
        Format::Json
    } else {
        Format::Spec
    };
    let located = |e: chainsynth::syntax::SpecErrors| PyValueError::new_err(e.render_plain());
    let p = spec::parse_any(name, text, format).map_err(located)?;
    match formula {
        Some(f) => p.with_formula(f).map_err(located),
        None => Ok(p),
    }
}

fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The canonical spec text of a problem (checks that it parses).
#[pyfunction]
fn canonical(name: &str, text: &str) -> PyResult<String> {
    Ok(spec::print(&problem(name, text, None)?))
}

/// Decides realizability; returns JSON {verdict, reason, certificate, stats}.
#[pyfunction]
#[pyo3(signature = (name, text, formula=None, timeout=None))]
fn check(name: &str, text: &str, formula: Option<&str>, timeout: Option<f64>) -> PyResult<String> {
    let p = problem(name, text, formula)?;
    let mut options = DecideOptions::default();
    if let Some(t) = timeout {
        if !(t.is_finite() && t >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "timeout must be a non-negative number of seconds, not {t}"
            )));
        }
        options.deadline = Some(std::time::Instant::now() + std::time::Duration::from_secs_f64(t));
    }
    let checked = chainsynth::synth::check(&p, &options);
    json(&serde_json::json!({
        "verdict": checked.verdict.verdict(),
        "reason": checked.reason,
        "certificate": chainsynth::report::evidence(&p, &checked),
        "stats": checked.stats,
    }))
}

/// Synthesizes and verifies a run; returns JSON {verified, report}, the
/// report being what `synth -o` writes.
#[pyfunction]
#[pyo3(signature = (name, text, formula=None))]
fn synth(name: &str, text: &str, formula: Option<&str>) -> PyResult<String> {
    let p = problem(name, text, formula)?;
    let run = chainsynth::synth::synthesize(&p, &Default::default());
    let report = chainsynth::report::run_report(&p, &run, chainsynth::control::Model::Euler);
    json(&serde_json::json!({ "verified": run.verified(), "report": report }))
}

/// Translates an LTL formula; returns HOA v1 text.
#[pyfunction]
#[pyo3(signature = (formula, buchi=false))]
fn translate(formula: &str, buchi: bool) -> PyResult<String> {
    let parsed = chainsynth::ltl::parse_named("<formula>", formula)
        .map_err(|e| PyValueError::new_err(e.render_plain()))?;
    let limits = chainsynth::automaton::TranslateLimits {
        deadline: None,
        max_states: Some(1_000_000),
    };
    let mut automaton = chainsynth::automaton::translate_limited(&parsed.formula, &limits)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    if buchi {
        automaton = chainsynth::automaton::degeneralize(&automaton);
    }
    let mut out = Vec::new();
    chainsynth::automaton::write_hoa(&automaton, Some(formula), &mut out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    String::from_utf8(out).map_err(|e| PyValueError::new_err(e.to_string()))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(canonical, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(synth, m)?)?;
    m.add_function(wrap_pyfunction!(translate, m)?)?;
    Ok(())
}
