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

/// Simplifies a formula in negation normal form by rules that hold on every
/// word: constants are absorbed, nested conjunctions and disjunctions are
/// flattened and deduplicated, `a & !a` is false, `G G a` is `G a`, `F G F a`
/// is `G F a`, `true U a` is `F a`, `false R a` is `G a`, `a W false` is `G a`,
/// `false M a` is false, and so on.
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
        And(v) => junction(v.iter().map(simplify), true),
        Or(v) => junction(v.iter().map(simplify), false),
        Globally(a) => match simplify(a) {
            c @ (True | False) => c,
            g @ Globally(_) => g,
            // G F G a = F G a.
            Finally(inner) if matches!(*inner, Globally(_)) => Finally(inner),
            a => Globally(Box::new(a)),
        },
        Finally(a) => match simplify(a) {
            c @ (True | False) => c,
            g @ Finally(_) => g,
            // F G F a = G F a.
            Globally(inner) if matches!(*inner, Finally(_)) => Globally(inner),
            a => Finally(Box::new(a)),
        },
        Until(a, b) => match (simplify(a), simplify(b)) {
            (_, c @ (True | False)) => c,
            (True, b) => simplify(&Finally(Box::new(b))),
            (False, b) => b,
            (a, b) if a == b => a,
            (a, b) => Until(Box::new(a), Box::new(b)),
        },
        Release(a, b) => match (simplify(a), simplify(b)) {
            (_, c @ (True | False)) => c,
            (False, b) => simplify(&Globally(Box::new(b))),
            (True, b) => b,
            (a, b) if a == b => a,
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
