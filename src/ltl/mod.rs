//! LTL formulas: the AST, the Spot/SPIN parser, the canonical printer, negation
//! normal form with cheap sound simplifications, and exact evaluation on lasso
//! words; hands a `Formula` to `automaton::translate`.
//!
//! Operators and precedence (loosest first), as in Spot:
//!
//! | level | operators |
//! |---|---|
//! | 1 | `<->` `<=>` `xor` `^` (left-associative) |
//! | 2 | `->` `=>` (right-associative) |
//! | 3 | `\|` `\|\|` |
//! | 4 | `&` `&&` |
//! | 5 | `U` `R` `W` `M` `V` (right-associative; `V` is SPIN's release) |
//! | 6 | `!` `~` `G` `F` `[]` `<>` (and the rejected `X`) |

mod lasso;
mod nnf;
pub(crate) mod parse;
mod timed;

/// The diagnostics of formulas, shared with `spec` (both parse over `syntax`).
pub use crate::syntax::{Span, SpecError, SpecErrorKind, SpecErrors};
pub use lasso::{Lasso, Letter};
pub use nnf::{negation_normal_form, simplify};
pub use parse::{
    expanded_size, parse, parse_named, parse_task, parse_tokens, ParsedFormula, MAX_DEPTH,
    MAX_EXPANDED,
};
pub use timed::{display_task, Timed, Window};

use std::collections::BTreeSet;
use std::fmt;

/// An LTL formula over named atomic propositions.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Formula {
    /// The constant true.
    True,
    /// The constant false.
    False,
    /// An atomic proposition: the name of a region.
    Atom(String),
    /// Negation.
    Not(Box<Formula>),
    /// Conjunction of two or more formulas.
    And(Vec<Formula>),
    /// Disjunction of two or more formulas.
    Or(Vec<Formula>),
    /// Implication.
    Implies(Box<Formula>, Box<Formula>),
    /// Equivalence.
    Equiv(Box<Formula>, Box<Formula>),
    /// Exclusive or.
    Xor(Box<Formula>, Box<Formula>),
    /// `a U b`: b eventually holds, and a holds until then.
    Until(Box<Formula>, Box<Formula>),
    /// `a R b`: b holds until and including the first a, or forever.
    Release(Box<Formula>, Box<Formula>),
    /// `a W b`: a holds until b, or forever.
    WeakUntil(Box<Formula>, Box<Formula>),
    /// `a M b`: like release, but a must eventually hold.
    StrongRelease(Box<Formula>, Box<Formula>),
    /// `G a`: a holds at every position.
    Globally(Box<Formula>),
    /// `F a`: a holds at some position.
    Finally(Box<Formula>),
}

impl Formula {
    /// An atomic proposition.
    pub fn atom(name: &str) -> Formula {
        Formula::Atom(name.to_string())
    }

    /// Conjunction; a single formula stays as it is and an empty list is `true`.
    pub fn and(mut parts: Vec<Formula>) -> Formula {
        match parts.len() {
            0 => Formula::True,
            1 => parts.pop().expect("one part"),
            _ => Formula::And(parts),
        }
    }

    /// Disjunction; a single formula stays as it is and an empty list is `false`.
    pub fn or(mut parts: Vec<Formula>) -> Formula {
        match parts.len() {
            0 => Formula::False,
            1 => parts.pop().expect("one part"),
            _ => Formula::Or(parts),
        }
    }

    /// Negation.
    #[allow(clippy::should_implement_trait)]
    pub fn not(f: Formula) -> Formula {
        Formula::Not(Box::new(f))
    }

    /// `G f`.
    pub fn globally(f: Formula) -> Formula {
        Formula::Globally(Box::new(f))
    }

    /// `F f`.
    pub fn finally(f: Formula) -> Formula {
        Formula::Finally(Box::new(f))
    }

    /// `a U b`.
    pub fn until(a: Formula, b: Formula) -> Formula {
        Formula::Until(Box::new(a), Box::new(b))
    }

    /// The direct subformulas, left to right.
    pub fn children(&self) -> Vec<&Formula> {
        use Formula::*;
        match self {
            True | False | Atom(_) => vec![],
            Not(a) | Globally(a) | Finally(a) => vec![a],
            And(v) | Or(v) => v.iter().collect(),
            Implies(a, b)
            | Equiv(a, b)
            | Xor(a, b)
            | Until(a, b)
            | Release(a, b)
            | WeakUntil(a, b)
            | StrongRelease(a, b) => vec![a, b],
        }
    }

    /// The names of all atomic propositions, sorted.
    pub fn atoms(&self) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            if let Formula::Atom(name) = f {
                out.insert(name.clone());
            }
            stack.extend(f.children());
        }
        out
    }

    /// Number of nodes in the syntax tree.
    pub fn size(&self) -> usize {
        1 + self.children().iter().map(|c| c.size()).sum::<usize>()
    }

    /// Whether only boolean connectives occur (no temporal operator).
    pub fn is_propositional(&self) -> bool {
        use Formula::*;
        match self {
            Until(..) | Release(..) | WeakUntil(..) | StrongRelease(..) | Globally(_)
            | Finally(_) => false,
            _ => self.children().iter().all(|c| c.is_propositional()),
        }
    }

    /// Precedence level for printing (see the module table); atoms bind tightest.
    fn level(&self) -> u8 {
        use Formula::*;
        match self {
            Equiv(..) | Xor(..) => 1,
            Implies(..) => 2,
            Or(_) => 3,
            And(_) => 4,
            Until(..) | Release(..) | WeakUntil(..) | StrongRelease(..) => 5,
            Not(_) | Globally(_) | Finally(_) => 6,
            True | False | Atom(_) => 7,
        }
    }
}

/// Writes `f`, parenthesised when its level is below `min_level`.
fn write_at(out: &mut fmt::Formatter<'_>, f: &Formula, min_level: u8) -> fmt::Result {
    if f.level() < min_level {
        write!(out, "({f})")
    } else {
        write!(out, "{f}")
    }
}

/// The canonical Spot-syntax printer: `parse(&f.to_string())` gives back `f`.
impl fmt::Display for Formula {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Formula::*;
        let level = self.level();
        let binary = |out: &mut fmt::Formatter<'_>, a, op: &str, b, left: u8, right: u8| {
            write_at(out, a, left)?;
            write!(out, " {op} ")?;
            write_at(out, b, right)
        };
        match self {
            True => write!(out, "true"),
            False => write!(out, "false"),
            Atom(name) => write!(out, "{name}"),
            Not(a) => {
                write!(out, "!")?;
                write_at(out, a, level)
            }
            Globally(a) => {
                write!(out, "G ")?;
                write_at(out, a, level)
            }
            Finally(a) => {
                write!(out, "F ")?;
                write_at(out, a, level)
            }
            And(parts) | Or(parts) => {
                let op = if matches!(self, And(_)) { " & " } else { " | " };
                for (i, p) in parts.iter().enumerate() {
                    if i > 0 {
                        write!(out, "{op}")?;
                    }
                    write_at(out, p, level + 1)?;
                }
                Ok(())
            }
            Equiv(a, b) => binary(out, a, "<->", b, level, level + 1),
            Xor(a, b) => binary(out, a, "xor", b, level, level + 1),
            Implies(a, b) => binary(out, a, "->", b, level + 1, level),
            Until(a, b) => binary(out, a, "U", b, level + 1, level),
            Release(a, b) => binary(out, a, "R", b, level + 1, level),
            WeakUntil(a, b) => binary(out, a, "W", b, level + 1, level),
            StrongRelease(a, b) => binary(out, a, "M", b, level + 1, level),
        }
    }
}

/// The benchmark's formula: `G !(o_1 | ... | o_m) & G F g_1 & ... & G F g_k`.
///
/// Obstacles are also excluded by the hard constraints; the conjunct is kept so
/// that the formula reads as the benchmark states it.
pub fn surveillance(goals: &[String], obstacles: &[String]) -> Formula {
    let mut parts = Vec::new();
    if !obstacles.is_empty() {
        let any = Formula::or(obstacles.iter().map(|o| Formula::atom(o)).collect());
        parts.push(Formula::globally(Formula::not(any)));
    }
    for g in goals {
        parts.push(Formula::globally(Formula::finally(Formula::atom(g))));
    }
    Formula::and(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printer_parenthesises_by_precedence() {
        let f = parse("(a | b) & c U (d U e) & (f -> g) -> h").unwrap();
        assert_eq!(f.to_string(), "(a | b) & c U d U e & (f -> g) -> h");
        assert_eq!(parse(&f.to_string()).unwrap(), f);
    }

    #[test]
    fn surveillance_formula_reads_like_the_benchmark() {
        let f = surveillance(&["g0".into(), "g1".into()], &["o0".into(), "o1".into()]);
        assert_eq!(f.to_string(), "G !(o0 | o1) & G F g0 & G F g1");
    }
}
