//! LTL to TGBA by formula expansion (a tableau construction with promises).
//!
//! Each state is a set of formulas (read as their conjunction). Expanding a
//! state rewrites it into a disjunction of terms `guard ∧ X next`, where
//! `guard` is a cube over the propositions and `next` the formulas that must
//! hold from the next letter on. A term that postpones an eventuality
//! (`a U b`, `F b`, `a M b`) carries a promise for it; an edge is in the
//! acceptance set of an eventuality when it carries no promise for it.
//!
//! Two devices keep automata small. States are normalised: conjuncts implied
//! by other conjuncts are dropped (so `F g ∧ G F g` is `G F g`). And a
//! fairness conjunct, one whose terms all lead to the same next state and one
//! of which has guard `true` (the shape of `G F g`), is not multiplied out
//! with the others: the state gets one edge where it is postponed and one edge
//! per fulfilling term carrying only that term's mark. Splitting an edge's
//! marks over several parallel edges keeps the language (a run can take them in
//! turn), so `G F g1 & ... & G F gk` yields one state with k + 1 edges instead
//! of 2^k.
//!
//! # References
//! - J.-M. Couvreur, "On-the-fly verification of linear temporal logic", FM 1999.
//! - A. Duret-Lutz, D. Poitrenaud, "SPOT: an extensible model checking library
//!   using transition-based generalized Büchi automata", MASCOTS 2004.

use std::collections::HashMap;
use std::rc::Rc;

use super::{Automaton, Cube, Edge, Marks, StateId};
use crate::ltl::{negation_normal_form, simplify, Formula};
use crate::scc::{reachable, tarjan};

type Id = u32;
const TRUE: Id = 0;
const FALSE: Id = 1;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Node {
    True,
    False,
    Literal(u32, bool),
    And(Vec<Id>),
    Or(Vec<Id>),
    Until(Id, Id),
    Release(Id, Id),
    WeakUntil(Id, Id),
    StrongRelease(Id, Id),
    Globally(Id),
    Finally(Id),
}

/// A disjunct of an expansion: `guard ∧ X (∧ next)`, postponing `promises`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Term {
    guard: Cube,
    promises: Vec<Id>,
    next: Vec<Id>,
}

impl Term {
    fn top() -> Term {
        Term {
            guard: Cube::top(),
            promises: Vec::new(),
            next: Vec::new(),
        }
    }

    fn postpone(id: Id, promise: bool) -> Term {
        Term {
            guard: Cube::top(),
            promises: if promise { vec![id] } else { Vec::new() },
            next: vec![id],
        }
    }

    fn and(&self, other: &Term) -> Option<Term> {
        Some(Term {
            guard: self.guard.and(&other.guard)?,
            promises: union(&self.promises, &other.promises),
            next: union(&self.next, &other.next),
        })
    }

    /// Whether `self` makes `other` redundant: weaker guard, fewer promises and
    /// fewer obligations.
    fn subsumes(&self, other: &Term) -> bool {
        other.guard.implies(&self.guard)
            && is_subset(&self.next, &other.next)
            && is_subset(&self.promises, &other.promises)
    }
}

fn union(a: &[Id], b: &[Id]) -> Vec<Id> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

fn is_subset(small: &[Id], large: &[Id]) -> bool {
    if small.len() > large.len() {
        return false;
    }
    let mut j = 0;
    for x in small {
        while j < large.len() && large[j] < *x {
            j += 1;
        }
        if j == large.len() || large[j] != *x {
            return false;
        }
        j += 1;
    }
    true
}

/// Drops duplicate and subsumed terms.
/// The limits of one translation, polled inside the expansion (one state's
/// expansion alone can be exponential); the first limit reached is kept and
/// every later product returns nothing, so the translation unwinds quickly.
struct Budget {
    deadline: Option<std::time::Instant>,
    reached: std::cell::Cell<Option<crate::limits::Limit>>,
    /// The limit was an expansion step beyond [`MAX_TERMS`].
    too_large: std::cell::Cell<bool>,
    polls: std::cell::Cell<u32>,
}

impl Budget {
    fn new(deadline: Option<std::time::Instant>) -> Rc<Budget> {
        Rc::new(Budget {
            deadline,
            reached: std::cell::Cell::new(None),
            too_large: std::cell::Cell::new(false),
            polls: std::cell::Cell::new(0),
        })
    }

    /// Whether work may go on; polls the clock and memory every 64 calls.
    fn go_on(&self) -> bool {
        if self.reached.get().is_some() {
            return false;
        }
        let polls = self.polls.get().wrapping_add(1);
        self.polls.set(polls);
        if polls.is_multiple_of(64) {
            self.reached.set(crate::limits::exceeded(self.deadline));
        }
        self.reached.get().is_none()
    }

    /// Whether `count` terms may be built; records why not.
    fn room_for(&self, count: usize) -> bool {
        if count > MAX_TERMS {
            self.too_large.set(true);
            self.reached.set(Some(crate::limits::Limit::Time));
            return false;
        }
        if !crate::limits::fits(count, std::mem::size_of::<Term>()) {
            self.reached.set(Some(crate::limits::Limit::Memory(
                crate::limits::memory_budget(),
            )));
            return false;
        }
        true
    }
}

/// Most terms one expansion step may build: beyond, sorting and pruning them
/// alone takes seconds, and the automaton would be far too large anyway.
pub const MAX_TERMS: usize = 1_000_000;

fn prune(mut terms: Vec<Term>, budget: &Budget) -> Vec<Term> {
    terms.sort();
    terms.dedup();
    // Subsumption is quadratic at worst; past this size it is skipped (it
    // only saves states).
    if terms.len() > 20_000 {
        return terms;
    }
    // A term is subsumed only by a smaller one (fewer literals, obligations
    // and promises), and subsumption is transitive: visiting terms by size,
    // each is compared with the kept ones only.
    let size = |t: &Term| t.guard.literals().len() + t.next.len() + t.promises.len();
    // One bit per literal, obligation and promise (modulo 64): a term whose
    // bits are not within another's cannot subsume it, which rules out most
    // pairs before the exact test.
    let signature = |t: &Term| -> [u64; 2] {
        let bit = |x: usize| 1u64 << (x % 64);
        let literals = t.guard.literals().iter().fold(0, |m, &(p, positive)| {
            m | bit(2 * p as usize + usize::from(positive))
        });
        let obligations = t.next.iter().fold(0, |m, &id| m | bit(id as usize));
        let promises = t.promises.iter().fold(0, |m, &id| m | bit(id as usize));
        [literals, obligations | promises.rotate_left(32)]
    };
    let signatures: Vec<[u64; 2]> = terms.iter().map(signature).collect();
    let mut by_size: Vec<usize> = (0..terms.len()).collect();
    by_size.sort_by_key(|&i| size(&terms[i]));
    let mut kept: Vec<usize> = Vec::new();
    let mut keep = vec![false; terms.len()];
    for i in by_size {
        if !budget.go_on() {
            return Vec::new();
        }
        let [li, oi] = signatures[i];
        let subsumed = kept.iter().any(|&j| {
            let [lj, oj] = signatures[j];
            lj & !li == 0 && oj & !oi == 0 && terms[j].subsumes(&terms[i])
        });
        if !subsumed {
            kept.push(i);
            keep[i] = true;
        }
    }
    terms
        .into_iter()
        .zip(keep)
        .filter_map(|(t, k)| k.then_some(t))
        .collect()
}

fn product(a: &[Term], b: &[Term], budget: &Budget) -> Vec<Term> {
    if !budget.go_on() || !budget.room_for(a.len().saturating_mul(b.len())) {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(a.len() * b.len());
    for x in a {
        if !budget.go_on() {
            return Vec::new();
        }
        for y in b {
            if let Some(t) = x.and(y) {
                out.push(t);
            }
        }
    }
    prune(out, budget)
}

struct Translator {
    nodes: Vec<Node>,
    /// Per node, the propositions it mentions (bit p mod 64): implication
    /// between nodes that share none is never derived, so it is not tried.
    mentions: Vec<u64>,
    index: HashMap<Node, Id>,
    expansions: HashMap<Id, Rc<Vec<Term>>>,
    normalized: HashMap<Vec<Id>, Option<Vec<Id>>>,
    budget: Rc<Budget>,
}

impl Translator {
    fn new() -> Translator {
        let mut t = Translator {
            nodes: Vec::new(),
            mentions: Vec::new(),
            index: HashMap::new(),
            expansions: HashMap::new(),
            normalized: HashMap::new(),
            budget: Budget::new(None),
        };
        t.intern(Node::True);
        t.intern(Node::False);
        t
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = self.nodes.len() as Id;
        let of = |k: &Id| self.mentions[*k as usize];
        let mentions = match &node {
            Node::True | Node::False => 0,
            Node::Literal(p, _) => 1u64 << (p % 64),
            Node::And(parts) | Node::Or(parts) => parts.iter().map(of).fold(0, |a, b| a | b),
            Node::Until(a, b)
            | Node::Release(a, b)
            | Node::WeakUntil(a, b)
            | Node::StrongRelease(a, b) => of(a) | of(b),
            Node::Globally(a) | Node::Finally(a) => of(a),
        };
        self.mentions.push(mentions);
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    /// A flattened, sorted conjunction (`is_and`) or disjunction of `parts`.
    fn junction(&mut self, parts: Vec<Id>, is_and: bool) -> Id {
        let (unit, zero) = if is_and { (TRUE, FALSE) } else { (FALSE, TRUE) };
        let mut flat = Vec::new();
        for p in parts {
            match &self.nodes[p as usize] {
                Node::And(inner) if is_and => flat.extend_from_slice(inner),
                Node::Or(inner) if !is_and => flat.extend_from_slice(inner),
                _ if p == unit => {}
                _ if p == zero => return zero,
                _ => flat.push(p),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        let complementary = flat.iter().any(|&p| match self.nodes[p as usize] {
            Node::Literal(a, positive) => self
                .index
                .get(&Node::Literal(a, !positive))
                .is_some_and(|q| flat.binary_search(q).is_ok()),
            _ => false,
        });
        if complementary {
            return zero;
        }
        match flat.len() {
            0 => unit,
            1 => flat[0],
            _ if is_and => self.intern(Node::And(flat)),
            _ => self.intern(Node::Or(flat)),
        }
    }

    /// Interns a formula in negation normal form.
    fn build(&mut self, f: &Formula, propositions: &[String]) -> Id {
        use Formula::*;
        let unary = |t: &mut Self, a: &Formula, make: fn(Id) -> Node| {
            let a = t.build(a, propositions);
            t.intern(make(a))
        };
        match f {
            True => TRUE,
            False => FALSE,
            Atom(name) => {
                let p = propositions.binary_search(name).expect("atom collected") as u32;
                self.intern(Node::Literal(p, true))
            }
            Not(a) => match &**a {
                Atom(name) => {
                    let p = propositions.binary_search(name).expect("atom collected") as u32;
                    self.intern(Node::Literal(p, false))
                }
                _ => unreachable!("negation normal form negates only atoms"),
            },
            And(parts) | Or(parts) => {
                let ids = parts.iter().map(|p| self.build(p, propositions)).collect();
                self.junction(ids, matches!(f, And(_)))
            }
            Globally(a) => unary(self, a, Node::Globally),
            Finally(a) => unary(self, a, Node::Finally),
            Until(a, b) | Release(a, b) | WeakUntil(a, b) | StrongRelease(a, b) => {
                let (a, b) = (self.build(a, propositions), self.build(b, propositions));
                self.intern(match f {
                    Until(..) => Node::Until(a, b),
                    Release(..) => Node::Release(a, b),
                    WeakUntil(..) => Node::WeakUntil(a, b),
                    _ => Node::StrongRelease(a, b),
                })
            }
            Implies(..) | Equiv(..) | Xor(..) => unreachable!("expanded by negation normal form"),
        }
    }

    /// Whether `g` implies `f` by syntactic rules (sound, incomplete).
    fn implies(&self, g: Id, f: Id) -> bool {
        use Node::*;
        if g == f || f == TRUE || g == FALSE {
            return true;
        }
        // Every rule below ends in `x == y`, `TRUE` or `FALSE` on parts:
        // two nodes that mention disjoint propositions never get there
        // unless one side is constant, which is handled above.
        if self.mentions[g as usize] & self.mentions[f as usize] == 0 {
            return false;
        }
        let (gn, fnode) = (&self.nodes[g as usize], &self.nodes[f as usize]);
        match (gn, fnode) {
            (_, And(fs)) => fs.iter().all(|&x| self.implies(g, x)),
            (Or(gs), _) => gs.iter().all(|&x| self.implies(x, f)),
            (_, Or(fs)) if fs.iter().any(|&x| self.implies(g, x)) => true,
            (And(gs), _) if gs.iter().any(|&x| self.implies(x, f)) => true,
            (Globally(a), _) if self.implies(*a, f) => true,
            (Globally(a), Globally(b)) => self.implies(*a, *b),
            (Globally(a), WeakUntil(x, _)) | (Globally(a), Release(_, x)) => self.implies(*a, *x),
            (_, Finally(b)) if self.implies(g, *b) => true,
            (Finally(a), Finally(b)) => self.implies(*a, *b),
            (_, Until(_, b)) | (_, WeakUntil(_, b)) if self.implies(g, *b) => true,
            (Until(a1, b1), Until(a2, b2)) | (WeakUntil(a1, b1), WeakUntil(a2, b2)) => {
                self.implies(*a1, *a2) && self.implies(*b1, *b2)
            }
            (Until(_, b1), Finally(b2)) => self.implies(*b1, *b2),
            _ => false,
        }
    }

    /// The state for a set of obligations: conjunctions split, `true` dropped,
    /// implied conjuncts removed; `None` if it contains `false`.
    fn normalize(&mut self, next: &[Id]) -> Option<Vec<Id>> {
        if let Some(cached) = self.normalized.get(next) {
            return cached.clone();
        }
        let mut flat = Vec::new();
        for &id in next {
            match &self.nodes[id as usize] {
                Node::And(parts) => flat.extend_from_slice(parts),
                _ => flat.push(id),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        let result = if flat.contains(&FALSE) {
            None
        } else {
            let mut kept: Vec<Id> = flat.iter().copied().filter(|&x| x != TRUE).collect();
            let mut k = 0;
            while k < kept.len() {
                let f = kept[k];
                if kept.iter().any(|&g| g != f && self.implies(g, f)) {
                    kept.remove(k);
                } else {
                    k += 1;
                }
            }
            Some(kept)
        };
        self.normalized.insert(next.to_vec(), result.clone());
        result
    }

    fn normalize_terms(&mut self, terms: Vec<Term>) -> Vec<Term> {
        let out = terms
            .into_iter()
            .filter_map(|mut t| {
                t.next = self.normalize(&t.next)?;
                Some(t)
            })
            .collect();
        prune(out, &self.budget)
    }

    /// The expansion of one formula into terms.
    fn expand(&mut self, id: Id) -> Rc<Vec<Term>> {
        if let Some(e) = self.expansions.get(&id) {
            return e.clone();
        }
        use Node::*;
        let budget = self.budget.clone();
        let terms = match self.nodes[id as usize].clone() {
            True => vec![Term::top()],
            False => vec![],
            Literal(p, positive) => vec![Term {
                guard: Cube::literal(p, positive),
                ..Term::top()
            }],
            And(parts) => parts.iter().fold(vec![Term::top()], |acc, &p| {
                let e = self.expand(p);
                product(&acc, &e, &budget)
            }),
            Or(parts) => {
                let mut all = Vec::new();
                for p in parts {
                    all.extend(self.expand(p).iter().cloned());
                }
                prune(all, &budget)
            }
            Until(a, b) => {
                let mut all = self.expand(b).to_vec();
                all.extend(product(
                    &self.expand(a),
                    &[Term::postpone(id, true)],
                    &budget,
                ));
                all
            }
            Finally(b) => {
                let mut all = self.expand(b).to_vec();
                all.push(Term::postpone(id, true));
                all
            }
            WeakUntil(a, b) => {
                let mut all = self.expand(b).to_vec();
                all.extend(product(
                    &self.expand(a),
                    &[Term::postpone(id, false)],
                    &budget,
                ));
                all
            }
            Release(a, b) | StrongRelease(a, b) => {
                let strong = matches!(self.nodes[id as usize], StrongRelease(..));
                let (ea, eb) = (self.expand(a), self.expand(b));
                let mut all = product(&ea, &eb, &budget);
                all.extend(product(&eb, &[Term::postpone(id, strong)], &budget));
                all
            }
            Globally(b) => product(&self.expand(b), &[Term::postpone(id, false)], &budget),
        };
        let terms = Rc::new(self.normalize_terms(terms));
        self.expansions.insert(id, terms.clone());
        terms
    }

    /// The outgoing terms of a state (a normalised set of conjuncts).
    fn expand_state(&mut self, state: &[Id]) -> Vec<Term> {
        let expansions: Vec<Rc<Vec<Term>>> = state.iter().map(|&c| self.expand(c)).collect();
        let eventualities: Vec<Vec<Id>> = expansions
            .iter()
            .map(|terms| {
                terms
                    .iter()
                    .fold(Vec::new(), |acc, t| union(&acc, &t.promises))
            })
            .collect();
        let mut owners: HashMap<Id, usize> = HashMap::new();
        for ev in &eventualities {
            for &e in ev {
                *owners.entry(e).or_default() += 1;
            }
        }
        let is_fair = |k: usize| {
            let terms = &expansions[k];
            terms.len() >= 2
                && !eventualities[k].is_empty()
                && eventualities[k].iter().all(|e| owners[e] == 1)
                && terms.iter().all(|t| t.next == terms[0].next)
                && terms.iter().any(|t| t.guard.is_top())
        };
        let (fair, plain): (Vec<usize>, Vec<usize>) = (0..state.len()).partition(|&k| is_fair(k));

        let mut base = vec![Term::top()];
        for &k in &plain {
            base = product(&base, &expansions[k], &self.budget);
        }
        let fair_promises = fair
            .iter()
            .fold(Vec::new(), |acc, &k| union(&acc, &eventualities[k]));
        let fair_next = fair
            .iter()
            .fold(Vec::new(), |acc, &k| union(&acc, &expansions[k][0].next));

        let mut out = Vec::new();
        for b in &base {
            let next = union(&b.next, &fair_next);
            out.push(Term {
                guard: b.guard.clone(),
                promises: union(&b.promises, &fair_promises),
                next: next.clone(),
            });
            for &k in &fair {
                for t in expansions[k].iter() {
                    let Some(guard) = b.guard.and(&t.guard) else {
                        continue;
                    };
                    for &m in &eventualities[k] {
                        if t.promises.contains(&m) {
                            continue;
                        }
                        let others: Vec<Id> =
                            fair_promises.iter().copied().filter(|&e| e != m).collect();
                        out.push(Term {
                            guard: guard.clone(),
                            promises: union(&b.promises, &others),
                            next: next.clone(),
                        });
                    }
                }
            }
        }
        self.normalize_terms(out)
    }
}

/// Translates an LTL formula into a transition-based generalized Büchi
/// automaton that accepts exactly the words satisfying it.
///
/// # Arguments
/// * `formula`: any formula (it is put in negation normal form and simplified).
///
/// # Returns
/// A trimmed automaton: every state can reach an accepting cycle, acceptance
/// sets that every edge carries are dropped, and the propositions are the
/// formula's atoms, sorted.
///
/// # Complexity
/// Exponential in the worst case, as any translation; linear for the
/// benchmark's `G !o & G F g1 & ... & G F gk` (one state, k + 1 edges), for
/// sequences `F(g1 & F(g2 & ...))` (k + 1 states) and ordered visits.
///
/// # Example
/// ```
/// let f = chainsynth::ltl::parse("G F a & G F b").unwrap();
/// let a = chainsynth::automaton::translate(&f);
/// assert_eq!((a.state_count(), a.acceptance_sets), (1, 2));
/// ```
pub fn translate(formula: &Formula) -> Automaton {
    translate_limited(formula, &TranslateLimits::default()).expect("no limits were set")
}

/// Limits on a translation.
#[derive(Clone, Debug, Default)]
pub struct TranslateLimits {
    /// Wall-clock deadline.
    pub deadline: Option<std::time::Instant>,
    /// Largest number of states.
    pub max_states: Option<usize>,
}

/// Why a translation stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TranslateError {
    /// The deadline passed.
    #[error("the time limit was reached while translating the formula")]
    Timeout,
    /// More states than allowed.
    #[error("the automaton of the formula needs more than {0} states")]
    TooManyStates(usize),
    /// The memory budget was used up.
    #[error("the memory budget of {} MiB (--max-memory) was used up while translating the formula", .0 >> 20)]
    OutOfMemory(usize),
    /// One state's expansion needs more terms than allowed.
    #[error(
        "the formula is too large to translate: one state's expansion needs more than {0} terms"
    )]
    ExpansionTooLarge(usize),
}

impl From<crate::limits::Limit> for TranslateError {
    fn from(limit: crate::limits::Limit) -> Self {
        match limit {
            crate::limits::Limit::Time => TranslateError::Timeout,
            crate::limits::Limit::Memory(budget) => TranslateError::OutOfMemory(budget),
        }
    }
}

/// Formulas up to this many nodes are checked for validity (equivalence to
/// true) by translating their negation; beyond, the second translation could
/// cost as much as the first.
const VALIDITY_CHECK_NODES: usize = 64;

/// [`translate`] under limits: stops with an error instead of running on.
///
/// A formula equivalent to true gets the one-state automaton of `true`: it is
/// valid exactly when the automaton of its negation is empty (checked for
/// formulas of at most 64 nodes). An unsatisfiable formula already gets the
/// empty automaton, as states that reach no accepting cycle are removed.
///
/// # Errors
/// A limit was reached.
pub fn translate_limited(
    formula: &Formula,
    limits: &TranslateLimits,
) -> Result<Automaton, TranslateError> {
    let automaton = translate_tableau(formula, limits)?;
    let nonempty = automaton.edges.iter().any(|out| !out.is_empty());
    if nonempty && automaton.edge_count() > 1 && formula.size() <= VALIDITY_CHECK_NODES {
        let negation = Formula::Not(Box::new(formula.clone()));
        let negated = translate_tableau(&negation, limits)?;
        if negated.edges.iter().all(|out| out.is_empty()) {
            let mut valid = translate_tableau(&Formula::True, limits)?;
            valid.propositions = automaton.propositions;
            return Ok(valid);
        }
    }
    Ok(automaton)
}

/// The tableau translation itself.
fn translate_tableau(
    formula: &Formula,
    limits: &TranslateLimits,
) -> Result<Automaton, TranslateError> {
    let propositions: Vec<String> = formula.atoms().into_iter().collect();
    let mut t = Translator::new();
    t.budget = Budget::new(limits.deadline);
    let root = {
        let nnf = simplify(&negation_normal_form(formula));
        t.build(&nnf, &propositions)
    };
    let mut states: Vec<Vec<Id>> = Vec::new();
    let mut ids: HashMap<Vec<Id>, StateId> = HashMap::new();
    let mut raw_edges: Vec<Vec<(Cube, Vec<Id>, StateId)>> = Vec::new();
    if let Some(initial) = t.normalize(&[root]) {
        ids.insert(initial.clone(), 0);
        states.push(initial);
    }
    let mut k = 0;
    while k < states.len() {
        if limits.max_states.is_some_and(|m| states.len() > m) {
            return Err(TranslateError::TooManyStates(
                limits.max_states.unwrap_or_default(),
            ));
        }
        if let Some(limit) = crate::limits::exceeded(limits.deadline) {
            return Err(limit.into());
        }
        let state = states[k].clone();
        let mut out = Vec::new();
        let terms = t.expand_state(&state);
        if let Some(limit) = t.budget.reached.get() {
            return Err(if t.budget.too_large.get() {
                TranslateError::ExpansionTooLarge(MAX_TERMS)
            } else {
                limit.into()
            });
        }
        for term in terms {
            let target = *ids.entry(term.next.clone()).or_insert_with(|| {
                states.push(term.next.clone());
                states.len() - 1
            });
            out.push((term.guard, term.promises, target));
        }
        raw_edges.push(out);
        k += 1;
    }
    // Number the acceptance sets in order of first promise.
    let mut set_of: HashMap<Id, usize> = HashMap::new();
    for out in &raw_edges {
        for (_, promises, _) in out {
            for &p in promises {
                let next = set_of.len();
                set_of.entry(p).or_insert(next);
            }
        }
    }
    let sets = set_of.len();
    let edges: Vec<Vec<Edge>> = raw_edges
        .into_iter()
        .map(|out| {
            out.into_iter()
                .map(|(guard, promises, target)| {
                    let mut marks = Marks::new();
                    for (s, promised) in promised_sets(sets, &promises, &set_of).enumerate() {
                        if !promised {
                            marks.insert(s);
                        }
                    }
                    Edge {
                        guard,
                        marks,
                        target,
                    }
                })
                .collect()
        })
        .collect();
    let automaton = Automaton {
        propositions,
        initial: 0,
        edges,
        acceptance_sets: sets,
        accepting_states: None,
    };
    Ok(simplify_automaton(automaton))
}

fn promised_sets<'a>(
    sets: usize,
    promises: &'a [Id],
    set_of: &'a HashMap<Id, usize>,
) -> impl Iterator<Item = bool> + 'a {
    let mut promised = vec![false; sets];
    for p in promises {
        promised[set_of[p]] = true;
    }
    promised.into_iter()
}

/// Removes states that reach no accepting cycle, merges edges whose guards
/// differ in one literal, drops acceptance sets that are redundant, and
/// renumbers states breadth-first from the initial state.
pub(crate) fn simplify_automaton(mut a: Automaton) -> Automaton {
    if a.edges.is_empty() {
        return empty_automaton(a.propositions);
    }
    let useful = useful_states(&a);
    if !useful[a.initial] {
        return empty_automaton(a.propositions);
    }
    for out in a.edges.iter_mut() {
        out.retain(|e| useful[e.target]);
        merge_edges(out);
    }
    reduce_acceptance_sets(&mut a);
    renumber(a)
}

fn empty_automaton(propositions: Vec<String>) -> Automaton {
    Automaton {
        propositions,
        initial: 0,
        edges: vec![Vec::new()],
        acceptance_sets: 0,
        accepting_states: None,
    }
}

/// Removes the states that reach no accepting cycle and renumbers the
/// rest; an automaton whose initial state is such a state becomes the
/// empty one (one state, no edge).
pub(crate) fn trim(mut a: Automaton) -> Automaton {
    let useful = useful_states(&a);
    if !useful[a.initial] {
        a.initial = 0;
        a.edges = vec![Vec::new()];
        a.accepting_states = a.accepting_states.map(|_| vec![false]);
        return a;
    }
    for out in a.edges.iter_mut() {
        out.retain(|e| useful[e.target]);
    }
    renumber(a)
}

/// States from which some accepting cycle is reachable.
pub(crate) fn useful_states(a: &Automaton) -> Vec<bool> {
    let n = a.state_count();
    let graph = a.graph();
    let components = tarjan(&graph, 0..n);
    let mut covered: Vec<Option<Marks>> = vec![None; components.count];
    for (q, out) in a.edges.iter().enumerate() {
        for e in out {
            if components.of[q] == components.of[e.target] {
                let c = covered[components.of[q]].get_or_insert_with(Marks::new);
                c.union_with(&e.marks);
                if let Some(acc) = &a.accepting_states {
                    if acc[q] {
                        c.insert(0);
                    }
                }
            }
        }
    }
    let needed = if a.accepting_states.is_some() {
        1
    } else {
        a.acceptance_sets
    };
    let accepting: Vec<bool> = covered
        .iter()
        .map(|c| {
            c.as_ref()
                .is_some_and(|m| (0..needed).all(|s| m.contains(s)))
        })
        .collect();
    // Components are in reverse topological order: successors come first.
    let mut useful_component = accepting.clone();
    let mut by_component: Vec<Vec<usize>> = vec![Vec::new(); components.count];
    for q in 0..n {
        by_component[components.of[q]].push(q);
    }
    for c in 0..components.count {
        if useful_component[c] {
            continue;
        }
        useful_component[c] = by_component[c].iter().any(|&q| {
            a.edges[q]
                .iter()
                .any(|e| components.of[e.target] != c && useful_component[components.of[e.target]])
        });
    }
    (0..n).map(|q| useful_component[components.of[q]]).collect()
}

fn merge_edges(out: &mut Vec<Edge>) {
    loop {
        let mut merged = None;
        'search: for i in 0..out.len() {
            for j in i + 1..out.len() {
                if out[i].target == out[j].target && out[i].marks == out[j].marks {
                    if let Some(cube) = out[i].guard.merge(&out[j].guard) {
                        merged = Some((i, j, cube));
                        break 'search;
                    }
                }
            }
        }
        let Some((i, j, cube)) = merged else { break };
        out[i].guard = cube;
        out.remove(j);
    }
    // A merged guard may now subsume another edge.
    let snapshot = out.clone();
    out.retain(|e| {
        !snapshot.iter().any(|f| {
            f != e
                && f.target == e.target
                && e.guard.implies(&f.guard)
                && is_superset(&f.marks, &e.marks)
        })
    });
    out.sort();
}

fn is_superset(big: &Marks, small: &Marks) -> bool {
    small.iter().all(|s| big.contains(s))
}

/// Drops sets that every edge carries and sets equal to an earlier set.
fn reduce_acceptance_sets(a: &mut Automaton) {
    let all: Vec<&Edge> = a.edges.iter().flatten().collect();
    let mut kept: Vec<usize> = Vec::new();
    for s in 0..a.acceptance_sets {
        let everywhere = all.iter().all(|e| e.marks.contains(s));
        let duplicate = kept.iter().any(|&t| {
            all.iter()
                .all(|e| e.marks.contains(s) == e.marks.contains(t))
        });
        if !everywhere && !duplicate {
            kept.push(s);
        }
    }
    if kept.len() == a.acceptance_sets {
        return;
    }
    for e in a.edges.iter_mut().flatten() {
        let mut marks = Marks::new();
        for (new, &old) in kept.iter().enumerate() {
            if e.marks.contains(old) {
                marks.insert(new);
            }
        }
        e.marks = marks;
    }
    a.acceptance_sets = kept.len();
}

/// Keeps the states reachable from the initial one, numbered breadth-first.
pub(crate) fn renumber(a: Automaton) -> Automaton {
    let seen = reachable(&a.graph(), a.initial);
    let mut order = vec![a.initial];
    let mut new_id = vec![usize::MAX; a.state_count()];
    new_id[a.initial] = 0;
    let mut k = 0;
    while k < order.len() {
        for e in &a.edges[order[k]] {
            if seen[e.target] && new_id[e.target] == usize::MAX {
                new_id[e.target] = order.len();
                order.push(e.target);
            }
        }
        k += 1;
    }
    let edges = order
        .iter()
        .map(|&q| {
            let mut out: Vec<Edge> = a.edges[q]
                .iter()
                .map(|e| Edge {
                    target: new_id[e.target],
                    ..e.clone()
                })
                .collect();
            out.sort();
            out
        })
        .collect();
    let accepting_states = a
        .accepting_states
        .as_ref()
        .map(|acc| order.iter().map(|&q| acc[q]).collect());
    Automaton {
        propositions: a.propositions,
        initial: 0,
        edges,
        acceptance_sets: a.acceptance_sets,
        accepting_states,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    fn sizes(s: &str) -> (usize, usize, usize) {
        let a = translate(&parse(s).unwrap());
        (a.state_count(), a.edge_count(), a.acceptance_sets)
    }

    #[test]
    fn surveillance_is_one_state_with_k_sets() {
        let goals: Vec<String> = (0..40).map(|i| format!("G F g{i}")).collect();
        let f = format!("G !o & {}", goals.join(" & "));
        assert_eq!(sizes(&f), (1, 41, 40));
    }

    #[test]
    fn sequence_has_k_plus_one_states() {
        assert_eq!(sizes("F (a & F (b & F c))").0, 4);
    }

    #[test]
    fn limits_stop_the_translation() {
        let seq = parse("F (a & F (b & F (c & F (d & F e))))").unwrap();
        let few = TranslateLimits {
            max_states: Some(3),
            ..TranslateLimits::default()
        };
        assert_eq!(
            translate_limited(&seq, &few),
            Err(TranslateError::TooManyStates(3))
        );
        let past = TranslateLimits {
            deadline: Some(std::time::Instant::now()),
            ..TranslateLimits::default()
        };
        assert_eq!(translate_limited(&seq, &past), Err(TranslateError::Timeout));
        assert_eq!(
            translate_limited(&seq, &TranslateLimits::default())
                .unwrap()
                .state_count(),
            6
        );
    }

    #[test]
    fn contradictions_and_tautologies() {
        assert_eq!(sizes("F a & G !a"), (1, 0, 0));
        assert_eq!(sizes("true"), (1, 1, 0));
        assert_eq!(sizes("G a"), (1, 1, 0));
    }

    #[test]
    fn syntactic_implication_rules() {
        let mut t = Translator::new();
        let props = vec!["a".to_string(), "b".to_string()];
        let mut id = |s: &str| {
            let f = simplify(&negation_normal_form(&parse(s).unwrap()));
            t.build(&f, &props)
        };
        let (gfa, fa, ga, a_or_b, a) = (id("G F a"), id("F a"), id("G a"), id("a | b"), id("a"));
        assert!(t.implies(gfa, fa));
        assert!(t.implies(ga, a_or_b));
        assert!(t.implies(ga, fa));
        assert!(!t.implies(fa, gfa));
        assert!(!t.implies(a_or_b, a));
    }
}
