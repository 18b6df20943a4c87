//! A deliberately simple check of LTL on a finite graph, written apart from
//! `automaton` and `ltl`'s simplifier so that `verify` never re-checks an
//! answer with the code that produced it.
//!
//! The formula is put in negation normal form here, over `U` and `R` only.
//! A product node is a graph node with a truth value for every `U` and `R`
//! subformula (the closure's temporal part); the other subformulas follow
//! from the node's label. An edge must respect the expansion laws
//! `a U b = b | (a & X(a U b))` and `a R b = b & (a | X(a R b))`, and a run is
//! accepted when, for every `a U b`, infinitely often `a U b` is false or `b`
//! holds (a generalised Büchi condition), found by the Emerson-Lei fixpoint.
//! Exponential in the number of temporal subformulas, so its callers bound it.

use crate::ltl::Formula;

/// A subformula in negation normal form; children come before parents.
#[derive(Clone, Debug)]
enum Node {
    True,
    False,
    Literal {
        atom: usize,
        positive: bool,
    },
    And(Vec<usize>),
    Or(Vec<usize>),
    Until {
        left: usize,
        right: usize,
        bit: usize,
    },
    Release {
        left: usize,
        right: usize,
        bit: usize,
    },
}

struct Closure {
    nodes: Vec<Node>,
    temporal: usize,
}

impl Closure {
    fn push(&mut self, node: Node) -> usize {
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// The truth of node `k` when it is a constant.
    fn constant(&self, k: usize) -> Option<bool> {
        match self.nodes[k] {
            Node::True => Some(true),
            Node::False => Some(false),
            _ => None,
        }
    }

    /// A constant node.
    fn truth(&mut self, value: bool) -> usize {
        self.push(if value { Node::True } else { Node::False })
    }

    /// `left U right` (`until`) or `left R right`. Constants fold away, so
    /// that they cost no temporal bit (random formulas nest them under
    /// `<->`, which builds both sides twice: `false W (true R false <-> true
    /// W true U b)` went past the product's limit on a grid of 729 cells):
    /// `a U b` and `a R b` are b's constant when it is one; `false U b` and
    /// `true R b` are `b`.
    fn temporal(&mut self, until: bool, left: usize, right: usize) -> usize {
        if let Some(value) = self.constant(right) {
            return self.truth(value);
        }
        if self.constant(left) == Some(!until) {
            return right;
        }
        let bit = self.temporal;
        self.temporal += 1;
        self.push(if until {
            Node::Until { left, right, bit }
        } else {
            Node::Release { left, right, bit }
        })
    }

    /// `f` (or its negation) in negation normal form.
    fn build(&mut self, f: &Formula, positive: bool, atoms: &[&str]) -> usize {
        use Formula as F;
        match f {
            F::True | F::False => self.truth(matches!(f, F::True) == positive),
            F::Atom(name) => match atoms.iter().position(|a| a == name) {
                Some(atom) => self.push(Node::Literal { atom, positive }),
                // An atom of no region never holds.
                None => self.push(if positive { Node::False } else { Node::True }),
            },
            F::Not(a) => self.build(a, !positive, atoms),
            F::And(parts) | F::Or(parts) => {
                let kids: Vec<usize> = parts
                    .iter()
                    .map(|p| self.build(p, positive, atoms))
                    .collect();
                let conjunction = matches!(f, F::And(_)) == positive;
                // A conjunction is false with a false part and drops its
                // true ones; a disjunction dually.
                if kids.iter().any(|&k| self.constant(k) == Some(!conjunction)) {
                    return self.truth(!conjunction);
                }
                let kids: Vec<usize> = kids
                    .into_iter()
                    .filter(|&k| self.constant(k) != Some(conjunction))
                    .collect();
                match kids.as_slice() {
                    [] => self.truth(conjunction),
                    [only] => *only,
                    _ => self.push(if conjunction {
                        Node::And(kids)
                    } else {
                        Node::Or(kids)
                    }),
                }
            }
            F::Implies(a, b) => {
                let or = F::Or(vec![F::Not(a.clone()), (**b).clone()]);
                self.build(&or, positive, atoms)
            }
            F::Equiv(a, b) | F::Xor(a, b) => {
                let same = F::Or(vec![
                    F::And(vec![(**a).clone(), (**b).clone()]),
                    F::And(vec![F::Not(a.clone()), F::Not(b.clone())]),
                ]);
                self.build(&same, positive == matches!(f, F::Equiv(..)), atoms)
            }
            F::Until(a, b) => {
                let (l, r) = (
                    self.build(a, positive, atoms),
                    self.build(b, positive, atoms),
                );
                self.temporal(positive, l, r)
            }
            F::Release(a, b) => {
                let (l, r) = (
                    self.build(a, positive, atoms),
                    self.build(b, positive, atoms),
                );
                self.temporal(!positive, l, r)
            }
            // a W b = b R (a | b).
            F::WeakUntil(a, b) => {
                let release = F::Release(
                    b.clone(),
                    Box::new(F::Or(vec![(**a).clone(), (**b).clone()])),
                );
                self.build(&release, positive, atoms)
            }
            // a M b = b U (a & b).
            F::StrongRelease(a, b) => {
                let until = F::Until(
                    b.clone(),
                    Box::new(F::And(vec![(**a).clone(), (**b).clone()])),
                );
                self.build(&until, positive, atoms)
            }
            // G a = false R a; F a = true U a.
            F::Globally(a) => {
                let release = F::Release(Box::new(F::False), a.clone());
                self.build(&release, positive, atoms)
            }
            F::Finally(a) => {
                let until = F::Until(Box::new(F::True), a.clone());
                self.build(&until, positive, atoms)
            }
        }
    }

    /// The truth of every subformula at a graph node whose label is `holds`,
    /// given the truth values `bits` of the temporal subformulas.
    fn values(&self, holds: &dyn Fn(usize) -> bool, bits: u64) -> Vec<bool> {
        let mut v = Vec::with_capacity(self.nodes.len());
        for n in &self.nodes {
            let value = match n {
                Node::True => true,
                Node::False => false,
                Node::Literal { atom, positive } => holds(*atom) == *positive,
                Node::And(kids) => kids.iter().all(|&k| v[k]),
                Node::Or(kids) => kids.iter().any(|&k| v[k]),
                Node::Until { bit, .. } | Node::Release { bit, .. } => bits >> bit & 1 == 1,
            };
            v.push(value);
        }
        v
    }

    /// What the expansion laws ask of the next node's bits: `None` when no
    /// successor can satisfy them, else the bits that must be 1 and must be 0.
    fn next_bits(&self, v: &[bool], bits: u64) -> Option<(u64, u64)> {
        let (mut one, mut zero) = (0u64, 0u64);
        for n in &self.nodes {
            let (left, right, bit, until) = match n {
                Node::Until { left, right, bit } => (*left, *right, *bit, true),
                Node::Release { left, right, bit } => (*left, *right, *bit, false),
                _ => continue,
            };
            let (a, b, now) = (v[left], v[right], bits >> bit & 1 == 1);
            let mask = 1u64 << bit;
            if until {
                // now <=> b | (a & next)
                match (now, b, a) {
                    (true, true, _) | (false, false, false) => {}
                    (true, false, true) => one |= mask,
                    (true, false, false) | (false, true, _) => return None,
                    (false, false, true) => zero |= mask,
                }
            } else {
                // now <=> b & (a | next)
                match (now, b, a) {
                    (true, true, true) | (false, false, _) => {}
                    (true, true, false) => one |= mask,
                    (true, false, _) | (false, true, true) => return None,
                    (false, true, false) => zero |= mask,
                }
            }
        }
        Some((one, zero))
    }

    /// Whether the node meets acceptance set `k` (the k-th until is false or
    /// fulfilled); with no until, every node is accepting.
    fn accepting(&self, v: &[bool], bits: u64, set: usize) -> bool {
        let mut count = 0;
        for n in &self.nodes {
            if let Node::Until { right, bit, .. } = n {
                if count == set {
                    return bits >> bit & 1 == 0 || v[*right];
                }
                count += 1;
            }
        }
        true
    }

    fn untils(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| matches!(n, Node::Until { .. }))
            .count()
    }
}

/// Whether some infinite path of the graph from `start` satisfies `formula`.
///
/// # Arguments
/// * `atoms`: the propositions `holds(node, k)` answers for, by index.
/// * `successors(node)`: the graph's edges (a node may list itself).
/// * `limit`: most product nodes to build; `None` beyond it.
pub fn exists_accepting_run(
    formula: &Formula,
    atoms: &[&str],
    holds: &dyn Fn(usize, usize) -> bool,
    successors: &dyn Fn(usize) -> Vec<usize>,
    start: usize,
    limit: usize,
) -> Option<bool> {
    let mut closure = Closure {
        nodes: Vec::new(),
        temporal: 0,
    };
    let root = closure.build(formula, true, atoms);
    if closure.temporal >= 24 {
        return None;
    }
    let assignments = 1u64 << closure.temporal;
    let sets = closure.untils().max(1);
    // Product nodes, numbered as reached: (graph node, bits).
    let mut index: std::collections::HashMap<(usize, u64), usize> = Default::default();
    let mut nodes: Vec<(usize, u64)> = Vec::new();
    let mut succ: Vec<Vec<usize>> = Vec::new();
    let mut marks: Vec<Vec<bool>> = Vec::new();
    let mut stack = Vec::new();
    let mut visit = |key: (usize, u64), nodes: &mut Vec<(usize, u64)>, stack: &mut Vec<usize>| {
        *index.entry(key).or_insert_with(|| {
            nodes.push(key);
            stack.push(nodes.len() - 1);
            nodes.len() - 1
        })
    };
    for bits in 0..assignments {
        let v = closure.values(&|k| holds(start, k), bits);
        if v[root] {
            visit((start, bits), &mut nodes, &mut stack);
        }
    }
    while let Some(i) = stack.pop() {
        if nodes.len() > limit {
            return None;
        }
        let (g, bits) = nodes[i];
        let v = closure.values(&|k| holds(g, k), bits);
        while marks.len() <= i {
            marks.push(Vec::new());
            succ.push(Vec::new());
        }
        marks[i] = (0..sets).map(|s| closure.accepting(&v, bits, s)).collect();
        let Some((one, zero)) = closure.next_bits(&v, bits) else {
            continue;
        };
        let free = !(one | zero) & (assignments - 1);
        let mut out = Vec::new();
        for h in successors(g) {
            // Every assignment of the free bits, by the subset walk.
            let mut sub = free;
            loop {
                let next = one | sub;
                out.push(visit((h, next), &mut nodes, &mut stack));
                if sub == 0 {
                    break;
                }
                sub = (sub - 1) & free;
            }
        }
        succ[i] = out;
    }
    let n = nodes.len();
    while marks.len() < n {
        marks.push(vec![false; sets]);
        succ.push(Vec::new());
    }
    // Emerson-Lei: the greatest set Z in which every node reaches, in one or
    // more steps inside Z, a node of Z in each acceptance set.
    let mut pred: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (v, out) in succ.iter().enumerate() {
        for &w in out {
            pred[w].push(v);
        }
    }
    let by_set: Vec<Vec<bool>> = (0..sets)
        .map(|s| marks.iter().map(|m| m[s]).collect())
        .collect();
    let mut z = vec![true; n];
    loop {
        let mut next = z.clone();
        for in_set in &by_set {
            let mut good = vec![false; n];
            let mut queue: Vec<usize> = (0..n).filter(|&v| z[v] && in_set[v]).collect();
            while let Some(w) = queue.pop() {
                for &v in &pred[w] {
                    if z[v] && !good[v] {
                        good[v] = true;
                        queue.push(v);
                    }
                }
            }
            for (keep, reaches) in next.iter_mut().zip(&good) {
                *keep &= *reaches;
            }
        }
        if next == z {
            return Some(z.iter().any(|&b| b));
        }
        z = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Formula {
        crate::ltl::parse(text).unwrap()
    }

    /// A lasso word as a graph: a path into a cycle, no self-loops.
    fn lasso_holds(formula: &str, word: &[&[usize]], cycle_from: usize) -> bool {
        let f = parse(formula);
        let atoms = ["a", "b"];
        let n = word.len();
        exists_accepting_run(
            &f,
            &atoms,
            &|node, k| word[node].contains(&k),
            &|node| vec![if node + 1 < n { node + 1 } else { cycle_from }],
            0,
            1_000_000,
        )
        .unwrap()
    }

    #[test]
    fn small_words() {
        // a, then b forever.
        let w: &[&[usize]] = &[&[0], &[1]];
        assert!(lasso_holds("a U b", w, 1));
        assert!(lasso_holds("F G b", w, 1));
        assert!(!lasso_holds("G F a", w, 1));
        assert!(lasso_holds("a W b", w, 1));
        assert!(!lasso_holds("G a", w, 1));
        assert!(lasso_holds("b R (a | b)", w, 1));
        // (a b) forever.
        assert!(lasso_holds("G F a & G F b", w, 0));
        assert!(!lasso_holds("F G a", w, 0));
        assert!(lasso_holds("G (a -> F b)", w, 0));
        assert!(lasso_holds("!(a M b)", w, 0));
        assert!(lasso_holds("a xor b", w, 0));
        assert!(!lasso_holds("a <-> b", w, 0));
    }

    /// Constants fold by the laws of U and R: on a, then b forever.
    #[test]
    fn constants_fold_by_the_laws() {
        let w: &[&[usize]] = &[&[0], &[1]];
        assert!(lasso_holds("false U b", &w[1..], 0));
        assert!(!lasso_holds("false U b", w, 1));
        assert!(!lasso_holds("a U false", w, 1));
        assert!(lasso_holds("a U true", w, 1));
        assert!(lasso_holds("true R a", w, 1));
        assert!(!lasso_holds("true R b", w, 1));
        assert!(lasso_holds("b R true", w, 1));
        assert!(!lasso_holds("a R false", w, 1));
        assert!(lasso_holds("F b & (false | b | false) W true", w, 1));
        assert!(!lasso_holds("(true & a & true) U (b & false)", w, 1));
    }

    /// A formula false by its constants is refuted at once: within a limit
    /// of one product node (before, it went past four million on a grid of
    /// 729 cells).
    #[test]
    fn a_formula_false_by_its_constants_is_refuted_at_once() {
        let f = parse("false W (true R false <-> true W true U b)");
        let found = exists_accepting_run(&f, &["b"], &|_, _| true, &|n| vec![n], 0, 1);
        assert_eq!(found, Some(false));
    }
}
