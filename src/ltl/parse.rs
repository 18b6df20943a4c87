//! Recursive-descent parser for LTL in Spot and SPIN syntax, over the shared
//! token stream; precedence follows the table in the module docs.

use super::{Formula, Timed, Window};
use crate::syntax::{
    lex, Span, Spanned, SpecError, SpecErrorKind, SpecErrors, Token, FORMULA_WORDS, KEYWORDS,
    NEXT_REASON,
};

/// Deepest nesting the parser accepts; deeper formulas get a clear error
/// instead of overflowing the stack of later recursive passes.
pub const MAX_DEPTH: usize = 200;

/// Largest size of a formula's negation normal form (and of its negation's)
/// beyond four times the formula's own size: `<->` and `xor` duplicate their
/// operands there, so a short chain of them could otherwise exhaust time and
/// memory downstream.
pub const MAX_EXPANDED: u64 = 50_000;

/// Sizes of the negation normal forms of `f` and of `!f`, saturating.
pub fn expanded_size(f: &Formula) -> u64 {
    // One pass per node: both polarities come from the children's pairs.
    fn sizes(f: &Formula) -> (u64, u64) {
        use Formula::*;
        match f {
            True | False => (1, 1),
            Atom(_) => (1, 2),
            Not(a) => {
                let (pos, neg) = sizes(a);
                (neg, pos)
            }
            Implies(a, b) => {
                let ((ap, an), (bp, bn)) = (sizes(a), sizes(b));
                (
                    1u64.saturating_add(an).saturating_add(bp),
                    1u64.saturating_add(ap).saturating_add(bn),
                )
            }
            Equiv(a, b) | Xor(a, b) => {
                // Both polarities: (a & b) | (!a & !b) and (a & !b) | (!a & b).
                let ((ap, an), (bp, bn)) = (sizes(a), sizes(b));
                let both = 3u64
                    .saturating_add(ap)
                    .saturating_add(an)
                    .saturating_add(bp)
                    .saturating_add(bn);
                (both, both)
            }
            _ => f
                .children()
                .into_iter()
                .fold((1u64, 1u64), |(pos, neg), c| {
                    let (p, n) = sizes(c);
                    (pos.saturating_add(p), neg.saturating_add(n))
                }),
        }
    }
    let (pos, neg) = sizes(f);
    pos.max(neg)
}

/// A parsed formula with the places where its propositions occur.
#[derive(Clone, Debug, PartialEq)]
pub struct ParsedFormula {
    /// The untimed formula (`true` when the task has only timed conjuncts).
    pub formula: Formula,
    /// The timed conjuncts (`F[a, b] p`, ...) beside it, with their spans.
    pub timed: Vec<(Timed, Span)>,
    /// Each occurrence of an atomic proposition with its span.
    pub atoms: Vec<(String, Span)>,
    /// The span of the whole formula.
    pub span: Span,
}

/// Parses a whole string as one untimed formula.
///
/// # Example
/// ```
/// let f = chainsynth::ltl::parse("GF goal & []!wall").unwrap();
/// assert_eq!(f.to_string(), "G F goal & G !wall");
/// ```
pub fn parse(src: &str) -> Result<Formula, SpecErrors> {
    parse_named("<formula>", src).map(|p| p.formula)
}

/// Parses a whole string as one untimed formula, naming the source `name` in
/// errors: a timed operator is an error here.
pub fn parse_named(name: &str, src: &str) -> Result<ParsedFormula, SpecErrors> {
    let parsed = parse_task(name, src)?;
    match parsed.timed.first() {
        None => Ok(parsed),
        Some((_, span)) => Err(SpecErrors::new(
            name,
            src,
            vec![SpecError::new(
                SpecErrorKind::TimedUnsupported,
                span.clone(),
                "a timed operator has no automaton: only untimed LTL is read here",
            )
            .with_help("drop the interval (`F goal`), or give the task to `check` or `synth` in a spec file or with --formula")],
        )),
    }
}

/// Parses a whole string as a task: an untimed formula with timed
/// conjuncts beside it, naming the source `name` in errors.
pub fn parse_task(name: &str, src: &str) -> Result<ParsedFormula, SpecErrors> {
    let tokens = lex(src);
    let mut pos = 0;
    let result =
        parse_tokens(&tokens, &mut pos, src.len()).and_then(|parsed| match tokens.get(pos) {
            None => Ok(parsed),
            Some(t) => Err(SpecError::new(
                SpecErrorKind::Syntax,
                t.span.clone(),
                format!("unexpected {} after the end of the formula", t.token),
            )
            .with_help("join formulas with an operator such as `&`, or add parentheses")),
        });
    result.map_err(|e| SpecErrors::new(name, src, vec![e]))
}

/// Parses one formula starting at `tokens[*pos]`, leaving `*pos` after it.
///
/// The formula ends at the first token that cannot continue it, so a spec
/// file's `spec` item ends where the next item keyword begins.
pub fn parse_tokens(
    tokens: &[Spanned],
    pos: &mut usize,
    src_len: usize,
) -> Result<ParsedFormula, SpecError> {
    let start = tokens.get(*pos).map_or(src_len, |t| t.span.start);
    let mut parser = Parser {
        tokens,
        pos: *pos,
        src_len,
        depth: 0,
        atoms: Vec::new(),
        timed: Vec::new(),
    };
    let formula = parser.equivalence()?;
    let (formula, timed) = split_timed(formula, parser.timed)?;
    *pos = parser.pos;
    let end = tokens[..parser.pos].last().map_or(start, |t| t.span.end);
    // Plain formulas expand to at most about twice their size; refuse only
    // the duplication that `<->` and `xor` bring.
    let expanded = expanded_size(&formula);
    if expanded > MAX_EXPANDED && expanded > 4 * formula.size() as u64 {
        return Err(SpecError::new(
            SpecErrorKind::TooLarge,
            start..end.max(start),
            format!("formula too large: expanding `<->` and `xor` gives more than {MAX_EXPANDED} nodes"),
        )
        .with_help("each `<->` or `xor` doubles its operands in negation normal form; name parts of the formula as regions or shorten the chain"));
    }
    Ok(ParsedFormula {
        formula,
        timed,
        atoms: parser.atoms,
        span: start..end.max(start),
    })
}

/// The parser stands each timed operator in the tree as an atom with this
/// prefix and its index; the spelling cannot be a region name (no name
/// holds a NUL), and `split_timed` removes every one before the tree leaves
/// the parser.
const TIMED_MARK: &str = "\0timed";

fn timed_index(f: &Formula) -> Option<usize> {
    match f {
        Formula::Atom(name) => name.strip_prefix(TIMED_MARK)?.parse().ok(),
        _ => None,
    }
}

/// Takes the timed operators out of the top-level conjunction (a negated
/// `F[a, b]` or `G[a, b]` is turned into the other); one anywhere else is
/// an error at its place.
fn split_timed(
    formula: Formula,
    found: Vec<(Timed, Span)>,
) -> Result<(Formula, Vec<(Timed, Span)>), SpecError> {
    if found.is_empty() {
        return Ok((formula, vec![]));
    }
    fn conjuncts(f: Formula, out: &mut Vec<Formula>) {
        match f {
            Formula::And(parts) => parts.into_iter().for_each(|p| conjuncts(p, out)),
            other => out.push(other),
        }
    }
    let mut parts = Vec::new();
    conjuncts(formula, &mut parts);
    let mut slots: Vec<Option<(Timed, Span)>> = found.into_iter().map(Some).collect();
    let mut timed = Vec::new();
    let mut untimed = Vec::new();
    for part in parts {
        let (index, negated) = match &part {
            Formula::Not(inner) => (timed_index(inner), true),
            other => (timed_index(other), false),
        };
        let Some(k) = index else {
            untimed.push(part);
            continue;
        };
        let (t, span) = slots[k]
            .take()
            .expect("each timed operator stands once in the tree");
        if !negated {
            timed.push((t, span));
            continue;
        }
        match t.negated() {
            Some(t) => timed.push((t, span)),
            None => {
                return Err(SpecError::new(
                    SpecErrorKind::TimedUnsupported,
                    span,
                    "a negated timed until is not supported",
                )
                .with_help(
                    "state what must hold instead, for example with `G[a, b]` and `F[a, b]`",
                ))
            }
        }
    }
    if let Some((_, span)) = slots.into_iter().flatten().next() {
        return Err(SpecError::new(
            SpecErrorKind::TimedUnsupported,
            span,
            "a timed operator may stand only as a conjunct of the whole task, not inside another operator",
        )
        .with_help("write it beside the rest, as in `G F home & F[0, 30] goal`"));
    }
    timed.sort_by_key(|(_, span)| span.start);
    Ok((Formula::and(untimed), timed))
}

/// Maps each spelling of an operator to one canonical spelling.
fn canonical_operator(text: &str) -> Option<&'static str> {
    Some(match text {
        "<->" | "<=>" => "<->",
        "xor" | "^" => "xor",
        "->" | "=>" => "->",
        "|" | "||" => "|",
        "&" | "&&" => "&",
        "U" => "U",
        "R" | "V" => "R",
        "W" => "W",
        "M" => "M",
        "!" | "~" => "!",
        "G" | "[]" => "G",
        "F" | "<>" => "F",
        "X" => "X",
        _ => return None,
    })
}

struct Parser<'a> {
    tokens: &'a [Spanned],
    pos: usize,
    src_len: usize,
    depth: usize,
    atoms: Vec<(String, Span)>,
    timed: Vec<(Timed, Span)>,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos).map(|t| &t.token)
    }

    /// The operator the next token spells, in canonical form, if it is one of `options`.
    fn peek_is(&self, options: &[&str]) -> Option<&'static str> {
        let text = match self.peek()? {
            Token::Symbol(s) => *s,
            Token::Ident(w) => w.as_str(),
            _ => return None,
        };
        let canonical = canonical_operator(text)?;
        options.contains(&text).then_some(canonical)
    }

    /// Whether the token `ahead` places past the next one opens an interval:
    /// 0 just after `F` or `G` (`F[`), 1 when the next token is `U` (`U[`).
    fn window_at(&self, ahead: usize) -> bool {
        matches!(
            self.tokens.get(self.pos + ahead).map(|t| &t.token),
            Some(Token::Symbol("["))
        )
    }

    /// The end of the last token read.
    fn last_end(&self) -> usize {
        self.pos
            .checked_sub(1)
            .and_then(|k| self.tokens.get(k))
            .map_or(self.src_len, |t| t.span.end)
    }

    /// Window ::= '[' Number ',' Number ']', closed, in seconds, 0 <= a <= b.
    fn window(&mut self) -> Result<Window, SpecError> {
        let start = self.here().start;
        let bound = |parser: &mut Self, after: &str| -> Result<f64, SpecError> {
            match parser.peek().cloned() {
                Some(Token::Number(x)) => {
                    parser.pos += 1;
                    Ok(x)
                }
                _ => Err(SpecError::new(
                    SpecErrorKind::Syntax,
                    parser.here(),
                    format!("expected a time in seconds {after}"),
                )
                .with_help("a timed operator reads `F[a, b] p`, with 0 <= a <= b in seconds")),
            }
        };
        self.pos += 1; // `[`
        let from = bound(self, "after `[`")?;
        self.expect(",", "between the bounds of the interval")?;
        let to = bound(self, "after `,`")?;
        self.expect("]", "to close the interval")?;
        let span = start..self.last_end();
        let bad = |message: String| {
            Err(SpecError::new(SpecErrorKind::BadInterval, span.clone(), message)
                .with_help("a timed operator reads `F[a, b] p`, with 0 <= a <= b finite seconds from the start of the run"))
        };
        if !from.is_finite() || !to.is_finite() {
            return bad("the interval's bounds must be finite".into());
        }
        if from < 0.0 {
            return bad(format!(
                "the interval begins at {from}, before the start of the run"
            ));
        }
        if to < from {
            return bad(format!(
                "empty interval: it ends at {to}, before it begins at {from}"
            ));
        }
        Ok(Window { from, to })
    }

    fn expect(&mut self, symbol: &str, why: &str) -> Result<(), SpecError> {
        match self.peek() {
            Some(Token::Symbol(s)) if *s == symbol => {
                self.pos += 1;
                Ok(())
            }
            _ => Err(SpecError::new(
                SpecErrorKind::Syntax,
                self.here(),
                format!("expected `{symbol}` {why}"),
            )),
        }
    }

    /// The operand of a timed operator: a formula over regions only.
    fn region_formula(&self, f: Formula, span: &Span) -> Result<Formula, SpecError> {
        if f.is_propositional() && !f.atoms().iter().any(|a| a.starts_with(TIMED_MARK)) {
            return Ok(f);
        }
        Err(SpecError::new(
            SpecErrorKind::TimedUnsupported,
            span.clone(),
            "the operand of a timed operator must be a formula over regions, without temporal operators",
        )
        .with_help("write `F[0, 10] (a | b)`; nest tasks in the untimed part instead"))
    }

    /// Records a timed operator and gives the atom that stands for it.
    fn stand_in(&mut self, timed: Timed, span: Span) -> Formula {
        self.timed.push((timed, span));
        Formula::Atom(format!("{TIMED_MARK}{}", self.timed.len() - 1))
    }

    fn here(&self) -> Span {
        self.tokens
            .get(self.pos)
            .map_or(self.src_len..self.src_len, |t| t.span.clone())
    }

    fn enter(&mut self) -> Result<(), SpecError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(SpecError::new(
                SpecErrorKind::TooDeep,
                self.here(),
                format!("formula nested more than {MAX_DEPTH} levels deep"),
            )
            .with_help("split the formula into named parts or flatten it"));
        }
        Ok(())
    }

    fn equivalence(&mut self) -> Result<Formula, SpecError> {
        self.enter()?;
        let mut left = self.implication()?;
        let mut chain = 0;
        while let Some(op) = self.peek_is(&["<->", "<=>", "xor", "^"]) {
            self.pos += 1;
            chain += 1;
            if self.depth + chain > MAX_DEPTH {
                return Err(SpecError::new(
                    SpecErrorKind::TooDeep,
                    self.here(),
                    format!("chain of equivalences longer than {MAX_DEPTH}"),
                ));
            }
            let right = self.implication()?;
            left = if op == "xor" {
                Formula::Xor(Box::new(left), Box::new(right))
            } else {
                Formula::Equiv(Box::new(left), Box::new(right))
            };
        }
        self.depth -= 1;
        Ok(left)
    }

    fn implication(&mut self) -> Result<Formula, SpecError> {
        self.enter()?;
        let left = self.disjunction()?;
        let result = if self.peek_is(&["->", "=>"]).is_some() {
            self.pos += 1;
            let right = self.implication()?;
            Formula::Implies(Box::new(left), Box::new(right))
        } else {
            left
        };
        self.depth -= 1;
        Ok(result)
    }

    fn disjunction(&mut self) -> Result<Formula, SpecError> {
        let mut parts = vec![self.conjunction()?];
        while self.peek_is(&["|", "||"]).is_some() {
            self.pos += 1;
            parts.push(self.conjunction()?);
        }
        Ok(Formula::or(parts))
    }

    fn conjunction(&mut self) -> Result<Formula, SpecError> {
        let mut parts = vec![self.binary()?];
        while self.peek_is(&["&", "&&"]).is_some() {
            self.pos += 1;
            parts.push(self.binary()?);
        }
        Ok(Formula::and(parts))
    }

    fn binary(&mut self) -> Result<Formula, SpecError> {
        self.enter()?;
        let left_start = self.here().start;
        let left = self.unary()?;
        let result = match self.peek_is(&["U", "R", "V", "W", "M"]) {
            Some("U") if self.window_at(1) => {
                self.pos += 1;
                let window = self.window()?;
                let right = self.binary()?;
                let span = left_start..self.last_end();
                let hold = self.region_formula(left, &span)?;
                let reach = self.region_formula(right, &span)?;
                self.stand_in(
                    Timed::Until {
                        window,
                        hold,
                        reach,
                    },
                    span,
                )
            }
            Some(op) => {
                self.pos += 1;
                let right = Box::new(self.binary()?);
                let left = Box::new(left);
                match op {
                    "U" => Formula::Until(left, right),
                    "R" => Formula::Release(left, right),
                    "W" => Formula::WeakUntil(left, right),
                    _ => Formula::StrongRelease(left, right),
                }
            }
            None => left,
        };
        self.depth -= 1;
        Ok(result)
    }

    fn unary(&mut self) -> Result<Formula, SpecError> {
        let Some(op) = self.peek_is(&["!", "~", "G", "[]", "F", "<>", "X"]) else {
            return self.atom();
        };
        if op == "X" {
            return Err(SpecError::new(
                SpecErrorKind::NextOperator,
                self.here(),
                "the next operator X is not allowed",
            )
            .with_help(NEXT_REASON));
        }
        let op_start = self.here().start;
        self.pos += 1;
        if op != "!" && self.window_at(0) {
            let window = self.window()?;
            self.enter()?;
            let operand = self.unary()?;
            self.depth -= 1;
            let span = op_start..self.last_end();
            let what = self.region_formula(operand, &span)?;
            let timed = if op == "G" {
                Timed::Always { window, what }
            } else {
                Timed::Eventually { window, what }
            };
            return Ok(self.stand_in(timed, span));
        }
        self.enter()?;
        let operand = Box::new(self.unary()?);
        self.depth -= 1;
        Ok(match op {
            "!" => Formula::Not(operand),
            "G" => Formula::Globally(operand),
            _ => Formula::Finally(operand),
        })
    }

    fn atom(&mut self) -> Result<Formula, SpecError> {
        let span = self.here();
        let expected = |found: &str| {
            SpecError::new(
                SpecErrorKind::Syntax,
                span.clone(),
                format!("expected a formula, found {found}"),
            )
            .with_help("a formula is a region name, `true`, `false`, an operator applied to formulas, or a parenthesised formula")
        };
        match self.peek().cloned() {
            None => Err(expected("the end of the input")),
            Some(Token::Ident(word)) => match word.as_str() {
                "true" => {
                    self.pos += 1;
                    Ok(Formula::True)
                }
                "false" => {
                    self.pos += 1;
                    Ok(Formula::False)
                }
                w if KEYWORDS.contains(&w) || FORMULA_WORDS.contains(&w) => {
                    Err(expected(&format!("the keyword `{w}`")))
                }
                _ => {
                    self.pos += 1;
                    self.atoms.push((word.clone(), span));
                    Ok(Formula::Atom(word))
                }
            },
            Some(Token::Number(x)) if x == 1.0 || x == 0.0 => {
                // Spot and SPIN accept 1 and 0 for true and false.
                self.pos += 1;
                Ok(if x == 1.0 {
                    Formula::True
                } else {
                    Formula::False
                })
            }
            Some(Token::Symbol("(")) => {
                self.pos += 1;
                let inner = self.equivalence()?;
                match self.peek() {
                    Some(Token::Symbol(")")) => {
                        self.pos += 1;
                        Ok(inner)
                    }
                    _ => Err(SpecError::new(
                        SpecErrorKind::Syntax,
                        self.here(),
                        "expected `)` to close the parenthesis",
                    )
                    .with_help(format!(
                        "the parenthesis opened at byte {} is not closed",
                        span.start
                    ))),
                }
            }
            Some(Token::Invalid(c)) => Err(SpecError::new(
                SpecErrorKind::InvalidCharacter,
                span.clone(),
                format!("unexpected character {c:?}"),
            )),
            Some(other) => Err(expected(&other.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Formula {
        parse(s).unwrap_or_else(|e| panic!("{s}: {}", e.render_plain()))
    }

    #[test]
    fn spot_and_spin_syntax_agree() {
        assert_eq!(p("[]<>a && <>[]b"), p("GF a & FG b"));
        assert_eq!(p("a V b"), p("a R b"));
        assert_eq!(p("a || !b"), p("a | ~b"));
        assert_eq!(p("a => b <=> c"), p("(a -> b) <-> c"));
    }

    #[test]
    fn binary_temporal_operators_bind_tighter_than_boolean() {
        assert_eq!(p("a & b U c"), p("a & (b U c)"));
        assert_eq!(p("a U b U c"), p("a U (b U c)"));
        assert_eq!(p("a -> b -> c"), p("a -> (b -> c)"));
    }

    #[test]
    fn next_is_rejected_with_the_reason() {
        let e = parse("G (a -> X b)").unwrap_err();
        assert_eq!(e.errors[0].kind, SpecErrorKind::NextOperator);
        assert_eq!(e.errors[0].span, 8..9);
        assert!(e.errors[0].help.as_ref().unwrap().contains("stutter"));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = "!".repeat(100_000) + "a";
        assert_eq!(
            parse(&deep).unwrap_err().errors[0].kind,
            SpecErrorKind::TooDeep
        );
        let parens = "(".repeat(100_000) + "a" + &")".repeat(100_000);
        assert_eq!(
            parse(&parens).unwrap_err().errors[0].kind,
            SpecErrorKind::TooDeep
        );
        let chain = vec!["a"; 100_000].join(" <-> ");
        assert_eq!(
            parse(&chain).unwrap_err().errors[0].kind,
            SpecErrorKind::TooDeep
        );
    }

    #[test]
    fn expanded_size_is_linear_in_nesting() {
        // A sequence 40 deep: each node is visited once, not twice per level
        // (that took 2^40 steps).
        let mut f = "F g0".to_string();
        for i in 1..40 {
            f = format!("F (g{i} & {f})");
        }
        let parsed = p(&f);
        assert!(expanded_size(&parsed) < 4 * parsed.size() as u64);
    }

    #[test]
    fn xor_chains_that_would_explode_are_refused() {
        let chain = |n: usize| {
            (0..n)
                .map(|i| format!("p{i}"))
                .collect::<Vec<_>>()
                .join(" ^ ")
        };
        assert!(parse(&chain(10)).is_ok());
        let e = parse(&chain(20)).unwrap_err();
        assert_eq!(e.errors[0].kind, SpecErrorKind::TooLarge);
        // Plain conjunctions of any width are fine.
        assert!(expanded_size(&p(&chain(2))) < 20);
    }

    #[test]
    fn wide_formulas_parse_flat() {
        let wide = (0..50_000)
            .map(|i| format!("G F g{i}"))
            .collect::<Vec<_>>()
            .join(" & ");
        match p(&wide) {
            Formula::And(parts) => assert_eq!(parts.len(), 50_000),
            other => panic!("not a conjunction: {other:?}"),
        }
    }

    #[test]
    fn errors_point_at_the_offending_token() {
        let e = parse("a & & b").unwrap_err();
        assert_eq!(e.errors[0].span, 4..5);
        let e = parse("(a | b").unwrap_err();
        assert!(e.errors[0].message.contains("`)`"));
        let e = parse("a b").unwrap_err();
        assert_eq!(e.errors[0].span, 2..3);
    }
}
