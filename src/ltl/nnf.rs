//! Negation normal form and cheap, sound simplifications.

use super::Formula;

/// Rewrites `f` so that negation applies only to atoms, and `->`, `<->` and
/// `xor` are expanded. The result has the same meaning on every word.
///
/// # Complexity
/// Linear, except that `<->` and `xor` duplicate their operands.
pub fn negation_normal_form(f: &Formula) -> Formula {
    nnf(f, false)
}

fn nnf(f: &Formula, negate: bool) -> Formula {
    use Formula::*;
    let b = |g: &Formula, neg: bool| Box::new(nnf(g, neg));
    match (f, negate) {
        (True, false) | (False, true) => True,
        (False, false) | (True, true) => False,
        (Atom(_), false) => f.clone(),
        (Atom(_), true) => Not(Box::new(f.clone())),
        (Not(a), _) => nnf(a, !negate),
        (And(v), false) | (Or(v), true) => And(v.iter().map(|g| nnf(g, negate)).collect()),
        (Or(v), false) | (And(v), true) => Or(v.iter().map(|g| nnf(g, negate)).collect()),
        (Implies(a, c), false) => Or(vec![nnf(a, true), nnf(c, false)]),
        (Implies(a, c), true) => And(vec![nnf(a, false), nnf(c, true)]),
        (Equiv(a, c), false) | (Xor(a, c), true) => Or(vec![
            And(vec![nnf(a, false), nnf(c, false)]),
            And(vec![nnf(a, true), nnf(c, true)]),
        ]),
        (Xor(a, c), false) | (Equiv(a, c), true) => Or(vec![
            And(vec![nnf(a, false), nnf(c, true)]),
            And(vec![nnf(a, true), nnf(c, false)]),
        ]),
        (Globally(a), false) | (Finally(a), true) => Globally(b(a, negate)),
        (Finally(a), false) | (Globally(a), true) => Finally(b(a, negate)),
        (Until(x, y), false) => Until(b(x, false), b(y, false)),
        (Until(x, y), true) => Release(b(x, true), b(y, true)),
        (Release(x, y), false) => Release(b(x, false), b(y, false)),
        (Release(x, y), true) => Until(b(x, true), b(y, true)),
        (WeakUntil(x, y), false) => WeakUntil(b(x, false), b(y, false)),
        (WeakUntil(x, y), true) => StrongRelease(b(x, true), b(y, true)),
        (StrongRelease(x, y), false) => StrongRelease(b(x, false), b(y, false)),
        (StrongRelease(x, y), true) => WeakUntil(b(x, true), b(y, true)),
    }
}

/// Whether `f` is a pure eventuality (Etessami and Holzmann): `F f` is
/// equivalent to `f`, so `f` holds at a position iff it holds at some later
/// one. `F g` is one; so are `G`, `&`, `|` of them and `a U b` when `b` is.
fn eventual(f: &Formula) -> bool {
    use Formula::*;
    match f {
        True | False | Finally(_) => true,
        Globally(a) => eventual(a),
        And(v) | Or(v) => v.iter().all(eventual),
        Until(_, b) => eventual(b),
        Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => eventual(a) && eventual(b),
        _ => false,
    }
}

/// Whether `f` is purely universal: `G f` is equivalent to `f`. `G g` is
/// one; so are `F`, `&`, `|` of them and `a R b` when `b` is.
fn universal(f: &Formula) -> bool {
    use Formula::*;
    match f {
        True | False | Globally(_) => true,
        Finally(a) => universal(a),
        And(v) | Or(v) => v.iter().all(universal),
        Release(_, b) => universal(b),
        Until(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => universal(a) && universal(b),
        _ => false,
    }
}

/// Whether `f` implies `g` on every word, by the syntactic rules of Somenzi
/// and Bloem (sound, not complete: `false` means "not shown"). Both are in
/// negation normal form. The rules branch on both sides, so the search is
/// given [`IMPLICATION_STEPS`] steps and answers "not shown" past them.
fn implies(f: &Formula, g: &Formula) -> bool {
    let mut steps = IMPLICATION_STEPS;
    implies_within(f, g, &mut steps)
}

/// Steps one implication test may take.
const IMPLICATION_STEPS: usize = 2_000;

fn implies_within(f: &Formula, g: &Formula, steps: &mut usize) -> bool {
    use Formula::*;
    if f == g || matches!(g, True) || matches!(f, False) {
        return true;
    }
    if *steps == 0 {
        return false;
    }
    *steps -= 1;
    let mut imp = |a: &Formula, b: &Formula| implies_within(a, b, steps);
    match (f, g) {
        (_, And(v)) => v.iter().all(|x| imp(f, x)),
        (Or(v), _) => v.iter().all(|x| imp(x, g)),
        (_, Or(v)) if v.iter().any(|x| imp(f, x)) => true,
        (And(v), _) if v.iter().any(|x| imp(x, g)) => true,
        // f => b => a U b; f => b => F b.
        (_, Until(_, b)) | (_, Finally(b)) if imp(f, b) => true,
        // a R b => b; G a => a.
        (Release(_, b), _) | (Globally(b), _) if imp(b, g) => true,
        // f => a & b => a R b.
        (_, Release(a, b)) if imp(f, a) && imp(f, b) => true,
        // a U b => g when a => g and b => g (one of them holds now).
        (Until(a, b), _) if imp(a, g) && imp(b, g) => true,
        (Globally(a), Globally(b)) | (Finally(a), Finally(b)) => imp(a, b),
        (Until(a, b), Until(c, d)) | (Release(a, b), Release(c, d)) => imp(a, c) && imp(b, d),
        _ => false,
    }
}

/// The negation of a formula in negation normal form, in that form.
fn negated(f: &Formula) -> Formula {
    nnf(f, true)
}

/// Most operands of one `&` or `|` compared pairwise for implication.
const MAX_IMPLICATION_PAIRS: usize = 32;

/// Simplifies a formula in negation normal form by rules that hold on every
/// word: constants are absorbed, nested conjunctions and disjunctions are
/// flattened and deduplicated, `a & !a` is false, `G G a` is `G a`, `F G F a`
/// is `G F a`, `true U a` is `F a`, `false R a` is `G a`, `a W false` is `G a`,
/// `false M a` is false; `F e` is `e` and `a U e` is `e` for a pure
/// eventuality `e`, `G u` is `u` and `a R u` is `u` for a purely universal
/// `u`; `F (a U b)` is `F b`, `G (a R b)` is `G b`; `F a | F b` is
/// `F (a | b)`, `G a & G b` is `G (a & b)`, `G F a | G F b` is `G F (a | b)`,
/// `F G a & F G b` is `F G (a & b)`; `(a U c) | (b U c)` is `(a | b) U c`,
/// `(a U b) & (a U c)` is `a U (b & c)`, and the duals for `R`.
///
/// # References
/// K. Etessami, G. Holzmann, "Optimizing Büchi automata", CONCUR 2000;
/// F. Somenzi, R. Bloem, "Efficient Büchi automata from LTL formulae", CAV 2000.
pub fn simplify(f: &Formula) -> Formula {
    use Formula::*;
    match f {
        True | False | Atom(_) => f.clone(),
        Not(a) => match simplify(a) {
            True => False,
            False => True,
            Not(inner) => *inner,
            a => Not(Box::new(a)),
        },
        And(v) => merge_temporal(junction(v.iter().map(simplify), true)),
        Or(v) => merge_temporal(junction(v.iter().map(simplify), false)),
        Globally(a) => match simplify(a) {
            c @ (True | False) => c,
            u if universal(&u) => u,
            // G (a R b) = G b.
            Release(_, b) => simplify(&Globally(b)),
            // G (a W b) = G (a | b).
            WeakUntil(a, b) => simplify(&Globally(Box::new(Or(vec![*a, *b])))),
            a => Globally(Box::new(a)),
        },
        Finally(a) => match simplify(a) {
            c @ (True | False) => c,
            e if eventual(&e) => e,
            // F (a U b) = F b.
            Until(_, b) => simplify(&Finally(b)),
            // F (a M b) = F (a & b).
            StrongRelease(a, b) => simplify(&Finally(Box::new(And(vec![*a, *b])))),
            a => Finally(Box::new(a)),
        },
        Until(a, b) => match (simplify(a), simplify(b)) {
            (_, c @ (True | False)) => c,
            (_, e) if eventual(&e) => e,
            (True, b) => simplify(&Finally(Box::new(b))),
            (False, b) => b,
            // a => b: b holds now.
            (a, b) if implies(&a, &b) => b,
            // !b => a: a holds wherever b does not, so only b is needed.
            (a, b) if implies(&negated(&b), &a) => simplify(&Finally(Box::new(b))),
            (a, b) => Until(Box::new(a), Box::new(b)),
        },
        Release(a, b) => match (simplify(a), simplify(b)) {
            (_, c @ (True | False)) => c,
            (_, u) if universal(&u) => u,
            (False, b) => simplify(&Globally(Box::new(b))),
            (True, b) => b,
            // b => a: the first b releases.
            (a, b) if implies(&b, &a) => b,
            // b => !a: a never holds with b, so nothing releases b.
            (a, b) if implies(&b, &negated(&a)) => simplify(&Globally(Box::new(b))),
            (a, b) => Release(Box::new(a), Box::new(b)),
        },
        WeakUntil(a, b) => match (simplify(a), simplify(b)) {
            (_, True) | (True, _) => True,
            (a, False) => simplify(&Globally(Box::new(a))),
            (False, b) => b,
            (a, b) if a == b => a,
            (a, b) => WeakUntil(Box::new(a), Box::new(b)),
        },
        StrongRelease(a, b) => match (simplify(a), simplify(b)) {
            (_, False) | (False, _) => False,
            (True, b) => b,
            (a, True) => simplify(&Finally(Box::new(a))),
            (a, b) if a == b => a,
            (a, b) => StrongRelease(Box::new(a), Box::new(b)),
        },
        Implies(..) | Equiv(..) | Xor(..) => simplify(&negation_normal_form(f)),
    }
}

/// Merges the temporal operands of a conjunction or disjunction that one
/// operator can carry: in `|`, `F a | F b` into `F (a | b)`, `G F a | G F b`
/// into `G F (a | b)`, `(a U b) | (a U c)` into `a U (b | c)`, `(a R c) |
/// (b R c)` into `(a | b) R c`; in `&` the duals (`G`, `F G`, `(a U c) &
/// (b U c)` into `(a & b) U c`, `(a R b) & (a R c)` into `a R (b & c)`).
fn merge_temporal(f: Formula) -> Formula {
    use Formula::*;
    let (parts, is_and) = match f {
        And(v) => (v, true),
        Or(v) => (v, false),
        other => return other,
    };
    let join = |v: Vec<Formula>| {
        if is_and {
            Formula::and(v)
        } else {
            Formula::or(v)
        }
    };
    // Operands of F (in |) or G (in &); of G F (in |) or F G (in &); and of
    // binary operators that share one operand, whose other operands are
    // joined: U in | and R in & share the left, R in | and U in & the right.
    let mut rest: Vec<Formula> = Vec::new();
    let mut unary: Vec<Formula> = Vec::new();
    let mut nested: Vec<Formula> = Vec::new();
    let mut same_left: Vec<(Formula, Vec<Formula>)> = Vec::new();
    let mut same_right: Vec<(Formula, Vec<Formula>)> = Vec::new();
    let push = |groups: &mut Vec<(Formula, Vec<Formula>)>, key: Formula, item: Formula| match groups
        .iter_mut()
        .find(|(k, _)| *k == key)
    {
        Some((_, items)) => items.push(item),
        None => groups.push((key, vec![item])),
    };
    for p in parts {
        match (p, is_and) {
            (Globally(inner), false) if matches!(*inner, Finally(_)) => match *inner {
                Finally(x) => nested.push(*x),
                _ => unreachable!("matched as F"),
            },
            (Finally(inner), true) if matches!(*inner, Globally(_)) => match *inner {
                Globally(x) => nested.push(*x),
                _ => unreachable!("matched as G"),
            },
            // Recurrences (`G F`, `F G`) stay apart: the tableau gives each
            // its own acceptance set, which `G (F a & F b)` would hide.
            (Finally(x), false) if !matches!(*x, Globally(_)) => unary.push(*x),
            (Globally(x), true) if !matches!(*x, Finally(_)) => unary.push(*x),
            (Until(a, b), false) | (Release(a, b), true) => push(&mut same_left, *a, *b),
            (Release(a, c), false) | (Until(a, c), true) => push(&mut same_right, *c, *a),
            (p, _) => rest.push(p),
        }
    }
    // The operands of one group as one formula. Each was simplified, and a
    // junction of formulas that are not pure eventualities (or universals)
    // is not one either, so the operator around it needs no new pass.
    let merged = |mut v: Vec<Formula>| match v.len() {
        1 => v.pop().expect("one operand"),
        _ => simplify(&join(v)),
    };
    let boxed = |f: Formula| Box::new(f);
    if !unary.is_empty() {
        let x = boxed(merged(unary));
        rest.push(if is_and { Globally(x) } else { Finally(x) });
    }
    if !nested.is_empty() {
        let x = boxed(merged(nested));
        rest.push(if is_and {
            Finally(boxed(Globally(x)))
        } else {
            Globally(boxed(Finally(x)))
        });
    }
    for (a, rights) in same_left {
        let (a, b) = (boxed(a), boxed(merged(rights)));
        rest.push(if is_and { Release(a, b) } else { Until(a, b) });
    }
    for (c, lefts) in same_right {
        let (a, c) = (boxed(merged(lefts)), boxed(c));
        rest.push(if is_and { Until(a, c) } else { Release(a, c) });
    }
    junction(rest.into_iter(), is_and)
}

/// Builds a flattened, deduplicated conjunction (`is_and`) or disjunction.
fn junction(parts: impl Iterator<Item = Formula>, is_and: bool) -> Formula {
    use Formula::*;
    let (unit, zero) = if is_and { (True, False) } else { (False, True) };
    let mut flat: Vec<Formula> = Vec::new();
    for p in parts {
        match p {
            And(inner) if is_and => flat.extend(inner),
            Or(inner) if !is_and => flat.extend(inner),
            p if p == unit => {}
            p if p == zero => return zero,
            p => flat.push(p),
        }
    }
    flat.sort();
    flat.dedup();
    // An operand implied by another adds nothing to `&`; one that implies
    // another adds nothing to `|`.
    if flat.len() <= MAX_IMPLICATION_PAIRS {
        let mut k = 0;
        while k < flat.len() {
            let redundant = (0..flat.len()).any(|j| {
                j != k
                    && if is_and {
                        implies(&flat[j], &flat[k])
                    } else {
                        implies(&flat[k], &flat[j])
                    }
            });
            if redundant {
                flat.remove(k);
            } else {
                k += 1;
            }
        }
        // a & !a, and a | !a, where the complement is implied.
        let contradiction = flat.iter().enumerate().any(|(i, x)| {
            flat.iter().enumerate().any(|(j, y)| {
                i != j
                    && if is_and {
                        implies(x, &negated(y))
                    } else {
                        implies(&negated(x), y)
                    }
            })
        });
        if contradiction {
            return zero;
        }
    }
    let has_complement = flat.iter().any(|p| match p {
        Not(a) => flat.binary_search(a).is_ok(),
        _ => false,
    });
    if has_complement {
        return zero;
    }
    if is_and {
        Formula::and(flat)
    } else {
        Formula::or(flat)
    }
}

#[cfg(test)]
mod tests {
    use super::super::parse;
    use super::*;

    fn simp(s: &str) -> String {
        simplify(&negation_normal_form(&parse(s).unwrap())).to_string()
    }

    #[test]
    fn negations_reach_the_atoms() {
        let f = negation_normal_form(&parse("!(a U G b) -> !(c W d)").unwrap());
        assert_eq!(f.to_string(), "a U G b | !c M !d");
        let g = negation_normal_form(&parse("!(a U G b)").unwrap());
        assert_eq!(g.to_string(), "!a R F !b");
    }

    #[test]
    fn simplifications_apply() {
        assert_eq!(simp("a & !a"), "false");
        assert_eq!(simp("true U (b | false)"), "F b");
        assert_eq!(simp("F G F a"), "G F a");
        assert_eq!(simp("G G (a & (a & true))"), "G a");
        assert_eq!(simp("a W false"), "G a");
    }
}
