//! Exact evaluation of LTL on ultimately periodic ("lasso") words u·v^ω.

use std::collections::BTreeSet;

use super::Formula;

/// One letter of a word: the set of propositions that hold.
pub type Letter = BTreeSet<String>;

/// The infinite word `prefix · cycle · cycle · ...`; `cycle` is never empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lasso {
    /// Letters read once.
    pub prefix: Vec<Letter>,
    /// Letters repeated forever.
    pub cycle: Vec<Letter>,
}

impl Lasso {
    /// A lasso; panics if `cycle` is empty, since such a word is finite.
    pub fn new(prefix: Vec<Letter>, cycle: Vec<Letter>) -> Lasso {
        assert!(!cycle.is_empty(), "a lasso needs a non-empty cycle");
        Lasso { prefix, cycle }
    }

    fn len(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }

    fn letter(&self, i: usize) -> &Letter {
        if i < self.prefix.len() {
            &self.prefix[i]
        } else {
            &self.cycle[i - self.prefix.len()]
        }
    }

    /// The position after `i` on the lasso (the last one loops back).
    fn successor(&self, i: usize) -> usize {
        if i + 1 < self.len() {
            i + 1
        } else {
            self.prefix.len()
        }
    }

    /// Whether `f` holds at the first position of the word.
    ///
    /// # Complexity
    /// O(|f| · |word|): each until or release is a fixpoint over the positions
    /// that stabilises after at most two sweeps.
    pub fn satisfies(&self, f: &Formula) -> bool {
        self.values(f)[0]
    }

    /// The truth value of `f` at every position of the lasso.
    fn values(&self, f: &Formula) -> Vec<bool> {
        use Formula::*;
        let n = self.len();
        match f {
            True => vec![true; n],
            False => vec![false; n],
            Atom(name) => (0..n).map(|i| self.letter(i).contains(name)).collect(),
            Not(a) => self.values(a).into_iter().map(|v| !v).collect(),
            And(parts) => parts.iter().fold(vec![true; n], |acc, p| {
                acc.iter()
                    .zip(self.values(p))
                    .map(|(x, y)| *x && y)
                    .collect()
            }),
            Or(parts) => parts.iter().fold(vec![false; n], |acc, p| {
                acc.iter()
                    .zip(self.values(p))
                    .map(|(x, y)| *x || y)
                    .collect()
            }),
            Implies(a, b) => self.zip(a, b, |x, y| !x || y),
            Equiv(a, b) => self.zip(a, b, |x, y| x == y),
            Xor(a, b) => self.zip(a, b, |x, y| x != y),
            Finally(a) => self.until(&vec![true; n], &self.values(a)),
            Globally(a) => self.release(&vec![false; n], &self.values(a)),
            Until(a, b) => self.until(&self.values(a), &self.values(b)),
            Release(a, b) => self.release(&self.values(a), &self.values(b)),
            // a W b = b R (a | b); a M b = b U (a & b).
            WeakUntil(a, b) => {
                let (a, b) = (self.values(a), self.values(b));
                let a_or_b: Vec<bool> = a.iter().zip(&b).map(|(x, y)| *x || *y).collect();
                self.release(&b, &a_or_b)
            }
            StrongRelease(a, b) => {
                let (a, b) = (self.values(a), self.values(b));
                let a_and_b: Vec<bool> = a.iter().zip(&b).map(|(x, y)| *x && *y).collect();
                self.until(&b, &a_and_b)
            }
        }
    }

    fn zip(&self, a: &Formula, b: &Formula, op: impl Fn(bool, bool) -> bool) -> Vec<bool> {
        self.values(a)
            .into_iter()
            .zip(self.values(b))
            .map(|(x, y)| op(x, y))
            .collect()
    }

    /// Least fixpoint of `v[i] = b[i] | (a[i] & v[succ i])`.
    fn until(&self, a: &[bool], b: &[bool]) -> Vec<bool> {
        self.fixpoint(false, |v, i| b[i] || (a[i] && v[self.successor(i)]))
    }

    /// Greatest fixpoint of `v[i] = b[i] & (a[i] | v[succ i])`.
    fn release(&self, a: &[bool], b: &[bool]) -> Vec<bool> {
        self.fixpoint(true, |v, i| b[i] && (a[i] || v[self.successor(i)]))
    }

    fn fixpoint(&self, start: bool, step: impl Fn(&[bool], usize) -> bool) -> Vec<bool> {
        let mut v = vec![start; self.len()];
        loop {
            let mut changed = false;
            for i in (0..self.len()).rev() {
                let next = step(&v, i);
                changed |= next != v[i];
                v[i] = next;
            }
            if !changed {
                return v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::parse;
    use super::*;

    fn letter(names: &[&str]) -> Letter {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn recurrence_and_persistence_on_a_cycle() {
        let w = Lasso::new(vec![letter(&["b"])], vec![letter(&["a"]), letter(&[])]);
        assert!(w.satisfies(&parse("G F a").unwrap()));
        assert!(!w.satisfies(&parse("F G a").unwrap()));
        assert!(w.satisfies(&parse("b U a").unwrap()));
        assert!(!w.satisfies(&parse("G (a | b)").unwrap()));
        assert!(w.satisfies(&parse("!a W a").unwrap()));
    }
}
