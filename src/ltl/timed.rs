//! Timed operators over closed intervals of seconds from the start of the run:
//! `F[a, b] p`, `G[a, b] p` and `p U[a, b] q`, the benchmark's timed-reach
//! form. They stand as top-level conjuncts of a task, beside its untimed
//! formula, over region formulas (no temporal operator inside), so the
//! untimed pipeline never sees them.

use std::fmt;

use super::Formula;

/// A closed interval of time, in seconds from the start of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Earliest time, at least 0.
    pub from: f64,
    /// Latest time, at least `from`.
    pub to: f64,
}

impl Window {
    /// Whether `t` lies in the window.
    pub fn contains(&self, t: f64) -> bool {
        self.from <= t && t <= self.to
    }
}

/// A timed conjunct of a task.
#[derive(Clone, Debug, PartialEq)]
pub enum Timed {
    /// `F[a, b] p`: p holds at some time in the window.
    Eventually {
        /// The window.
        window: Window,
        /// The region formula.
        what: Formula,
    },
    /// `G[a, b] p`: p holds at every time in the window.
    Always {
        /// The window.
        window: Window,
        /// The region formula.
        what: Formula,
    },
    /// `p U[a, b] q`: q holds at some time t in the window, and p at every
    /// time before t.
    Until {
        /// The window.
        window: Window,
        /// What holds until then.
        hold: Formula,
        /// What is reached in the window.
        reach: Formula,
    },
}

impl Timed {
    /// The window of the operator.
    pub fn window(&self) -> Window {
        match self {
            Timed::Eventually { window, .. }
            | Timed::Always { window, .. }
            | Timed::Until { window, .. } => *window,
        }
    }

    /// The negation, when it is again a timed conjunct: `!F[a, b] p` is
    /// `G[a, b] !p` and `!G[a, b] p` is `F[a, b] !p`; a negated until is not.
    pub fn negated(self) -> Option<Timed> {
        match self {
            Timed::Eventually { window, what } => Some(Timed::Always {
                window,
                what: negate(what),
            }),
            Timed::Always { window, what } => Some(Timed::Eventually {
                window,
                what: negate(what),
            }),
            Timed::Until { .. } => None,
        }
    }

    /// The region names it mentions.
    pub fn atoms(&self) -> std::collections::BTreeSet<String> {
        match self {
            Timed::Eventually { what, .. } | Timed::Always { what, .. } => what.atoms(),
            Timed::Until { hold, reach, .. } => {
                let mut atoms = hold.atoms();
                atoms.extend(reach.atoms());
                atoms
            }
        }
    }
}

fn negate(f: Formula) -> Formula {
    match f {
        Formula::Not(inner) => *inner,
        other => Formula::not(other),
    }
}

/// Writes a region formula as an operand: atoms, constants and negations
/// bare, anything else in parentheses.
fn operand(out: &mut fmt::Formatter<'_>, f: &Formula) -> fmt::Result {
    match f {
        Formula::Atom(_) | Formula::True | Formula::False | Formula::Not(_) => write!(out, "{f}"),
        _ => write!(out, "({f})"),
    }
}

impl fmt::Display for Window {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(out, "[{}, {}]", self.from, self.to)
    }
}

/// Spot-like syntax that the parser reads back: `F[0, 5] goal`.
impl fmt::Display for Timed {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Timed::Eventually { window, what } => {
                write!(out, "F{window} ")?;
                operand(out, what)
            }
            Timed::Always { window, what } => {
                write!(out, "G{window} ")?;
                operand(out, what)
            }
            Timed::Until {
                window,
                hold,
                reach,
            } => {
                operand(out, hold)?;
                write!(out, " U{window} ")?;
                operand(out, reach)
            }
        }
    }
}

/// A whole task: the untimed formula and the timed conjuncts, printed so
/// that the parser reads it back (the untimed part in parentheses unless
/// it is a conjunction or binds tighter).
pub fn display_task(formula: &Formula, timed: &[Timed]) -> String {
    if timed.is_empty() {
        return formula.to_string();
    }
    let mut parts: Vec<String> = Vec::new();
    match formula {
        Formula::True => {}
        Formula::And(_)
        | Formula::Atom(_)
        | Formula::Not(_)
        | Formula::Globally(_)
        | Formula::Finally(_) => parts.push(formula.to_string()),
        other => parts.push(format!("({other})")),
    }
    parts.extend(timed.iter().map(Timed::to_string));
    parts.join(" & ")
}
