//! Problems: the spec-file language (grammar/spec.ebnf), the benchmark's
//! version-0 JSON instances, semantic checks and the canonical printer; hands
//! a checked `Problem` to `automaton` and `abstraction`.

mod json;
mod parser;
mod printer;

/// The diagnostics of spec files, shared with `ltl` (both parse over `syntax`).
pub use crate::syntax::{Span, SpecError, SpecErrorKind, SpecErrors};
pub use json::{from_json, to_json};
pub use parser::parse;
pub use printer::print;

use std::path::Path;

use crate::geometry::Shape;
use crate::ltl::{self, Formula, Timed};
use crate::syntax::did_you_mean;

/// A named region of the workspace.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Its name, which is also its atomic proposition.
    pub name: String,
    /// Its closed set.
    pub shape: Shape,
}

/// A complete problem: dynamics, workspace, regions and the task.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Output dimension d.
    pub dims: usize,
    /// Number of integrators r (the input is the r-th derivative).
    pub order: usize,
    /// The input set U.
    pub input: Shape,
    /// Zero-order-hold period in seconds, if the input is sampled.
    pub period: Option<f64>,
    /// The workspace Y; the output must stay inside it.
    pub workspace: Shape,
    /// Named regions (goals, home, ...): the propositions of the formula.
    pub regions: Vec<Region>,
    /// Obstacles: the output must never enter them.
    pub obstacles: Vec<Region>,
    /// Initial state, length `dims * order`, index `i * dims + j` for the i-th
    /// derivative of coordinate j.
    pub init: Vec<f64>,
    /// The task, over region and obstacle names (its untimed part).
    pub formula: Formula,
    /// The task's timed conjuncts (`F[0, 30] goal`), beside `formula`.
    pub timed: Vec<Timed>,
}

impl Problem {
    /// The start position (the first `dims` entries of the state).
    pub fn start(&self) -> &[f64] {
        &self.init[..self.dims]
    }

    /// The whole task as the spec language writes it: the untimed formula
    /// and the timed conjuncts.
    pub fn task(&self) -> String {
        ltl::display_task(&self.formula, &self.timed)
    }

    /// The regions the formula names, in declaration order: the only ones
    /// whose truth can change the formula's (obstacles aside).
    pub fn formula_regions(&self) -> impl Iterator<Item = &Region> + '_ {
        let atoms = self.formula.atoms();
        self.regions.iter().filter(move |r| atoms.contains(&r.name))
    }

    /// The region names the whole task mentions, timed conjuncts included.
    pub fn task_atoms(&self) -> std::collections::BTreeSet<String> {
        let mut named = self.formula.atoms();
        for t in &self.timed {
            named.extend(t.atoms());
        }
        named
    }

    /// Whether every derivative of the initial state is zero.
    pub fn starts_at_rest(&self) -> bool {
        self.init[self.dims..].iter().all(|&v| v == 0.0)
    }

    /// All region and obstacle names, in declaration order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.regions
            .iter()
            .chain(&self.obstacles)
            .map(|r| r.name.as_str())
    }

    /// Whether the formula is the benchmark's, which is all a version-0
    /// instance can say: `G F` of every region, in any order, next to
    /// conjuncts `G !o` or `G !(o1 | o2 ...)` over obstacles only (which the
    /// hard constraints imply anyway).
    pub fn has_benchmark_formula(&self) -> bool {
        if !self.timed.is_empty() {
            return false;
        }
        let conjuncts: Vec<&Formula> = match &self.formula {
            Formula::And(parts) => parts.iter().collect(),
            Formula::True => Vec::new(),
            other => vec![other],
        };
        let is_obstacle = |f: &Formula| matches!(f, Formula::Atom(a) if self.obstacles.iter().any(|o| &o.name == a));
        let mut visited = Vec::new();
        for c in conjuncts {
            match c {
                Formula::Globally(inner) => match inner.as_ref() {
                    Formula::Finally(goal) => match goal.as_ref() {
                        Formula::Atom(g) if self.regions.iter().any(|r| &r.name == g) => {
                            visited.push(g.as_str())
                        }
                        _ => return false,
                    },
                    Formula::Not(avoided) => {
                        let fine = match avoided.as_ref() {
                            Formula::Or(parts) => parts.iter().all(is_obstacle),
                            other => is_obstacle(other),
                        };
                        if !fine {
                            return false;
                        }
                    }
                    _ => return false,
                },
                _ => return false,
            }
        }
        visited.sort_unstable();
        visited.dedup();
        visited.len() == self.regions.len()
    }

    /// The same world with another task, parsed from `text` (Spot or SPIN syntax);
    /// every proposition must name a region or obstacle.
    pub fn with_formula(&self, text: &str) -> Result<Problem, SpecErrors> {
        let parsed = ltl::parse_task("--formula", text)?;
        let errors = self.unknown_atoms(&parsed.atoms);
        if !errors.is_empty() {
            return Err(SpecErrors::new("--formula", text, errors));
        }
        Ok(Problem {
            formula: parsed.formula,
            timed: parsed.timed.into_iter().map(|(t, _)| t).collect(),
            ..self.clone()
        })
    }

    /// Errors for each proposition occurrence that names no region.
    fn unknown_atoms(&self, atoms: &[(String, Span)]) -> Vec<SpecError> {
        let declared: std::collections::HashSet<&str> = self.names().collect();
        atoms
            .iter()
            .filter(|(name, _)| !declared.contains(name.as_str()))
            .map(|(name, span)| {
                let mut e = SpecError::new(
                    SpecErrorKind::UnknownRegion,
                    span.clone(),
                    format!("`{name}` is not a declared region or obstacle"),
                );
                e.help = Some(match did_you_mean(name, self.names()) {
                    Some(close) => format!("did you mean `{close}`?"),
                    None => format!(
                        "declare it with `region {name} = box [...]`, or use one of: {}",
                        self.names().collect::<Vec<_>>().join(", ")
                    ),
                });
                e
            })
            .collect()
    }
}

/// Which input format a file is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A `.spec` file in the chainsynth spec language.
    Spec,
    /// A version-0 fmrbenchmark problem instance.
    Json,
}

/// Guesses the format: `.json` files, or text starting with `{`, are JSON.
pub fn detect_format(path: &Path, src: &str) -> Format {
    let json_extension = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if json_extension || src.trim_start().starts_with('{') {
        Format::Json
    } else {
        Format::Spec
    }
}

/// Parses a problem in either format; `name` is used in diagnostics.
pub fn parse_any(name: &str, src: &str, format: Format) -> Result<Problem, SpecErrors> {
    match format {
        Format::Spec => parse(name, src),
        Format::Json => from_json(name, src),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORLD: &str = "system { dims 1 order 1 input box [-1, 1] }\n\
        workspace box [-10, 10]\nregion goal_0 = box [1, 2]\ninit [0]\nspec F goal_0\n";

    #[test]
    fn another_formula_over_the_same_regions() {
        let p = parse("w.spec", WORLD).unwrap();
        let q = p.with_formula("G F goal_0").unwrap();
        assert_eq!(q.formula.to_string(), "G F goal_0");
        let e = p.with_formula("F goal_O").unwrap_err();
        assert_eq!(e.errors[0].kind, SpecErrorKind::UnknownRegion);
        assert_eq!(e.errors[0].help.as_deref(), Some("did you mean `goal_0`?"));
    }
}
