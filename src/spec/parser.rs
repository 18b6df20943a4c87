//! The spec-file parser: recursive descent over tokens, recovering at each item
//! keyword so that every error of a file is reported, then semantic checks.
//! Productions are named as in grammar/spec.ebnf.

use super::{Problem, Region};
use crate::geometry::{BoxRegion, Polytope, Shape};
use crate::ltl::{self, Formula, ParsedFormula};
use crate::syntax::{
    lex, Span, Spanned, SpecError, SpecErrorKind, SpecErrors, Token, FORMULA_WORDS, KEYWORDS,
    PRODUCT_WORD,
};

/// Item keywords, where the parser resumes after an error.
const ITEM_KEYWORDS: &[&str] = &["system", "workspace", "region", "obstacle", "init", "spec"];

/// Largest accepted `dims` and `order`: beyond them the state would not fit in memory anyway.
const MAX_COUNT: f64 = 1024.0;

/// Parses and checks a spec file.
///
/// # Arguments
/// * `name`: the file name shown in diagnostics.
/// * `src`: the file's text.
///
/// # Returns
/// The problem, or every error found (syntax errors in all items, then
/// semantic errors: dimensions, names, undeclared propositions, empty boxes).
///
/// # Example
/// ```
/// let p = chainsynth::spec::parse("w.spec", "
///     system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
///     workspace box [-10, 10]^2
///     region goal = box [4, 6] x [4, 6]
///     init [0, 0]
///     spec G F goal").unwrap();
/// assert_eq!((p.dims, p.order, p.init.len()), (2, 2, 4));
/// ```
pub fn parse(name: &str, src: &str) -> Result<Problem, SpecErrors> {
    let mut parser = Parser {
        tokens: lex(src),
        pos: 0,
        src_len: src.len(),
        errors: Vec::new(),
        draft: Draft::default(),
    };
    parser.spec_file();
    let problem = parser.check();
    match problem {
        Some(p) if parser.errors.is_empty() => Ok(p),
        _ => Err(SpecErrors::new(name, src, parser.errors)),
    }
}

/// A set (box or polytope) with where it was written.
#[derive(Clone, Debug)]
struct SetAst {
    shape: Shape,
    span: Span,
}

#[derive(Default)]
struct SystemDraft {
    dims: Option<(usize, Span)>,
    order: Option<(usize, Span)>,
    input: Option<SetAst>,
    period: Option<(f64, Span)>,
}

#[derive(Default)]
struct Draft {
    system: Option<(Span, SystemDraft)>,
    workspace: Option<SetAst>,
    regions: Vec<(String, Span, SetAst, bool)>,
    init: Option<(Vec<f64>, Span)>,
    spec: Option<ParsedFormula>,
    /// Items whose parse failed: not reported again as missing.
    attempted: Vec<String>,
}

struct Parser {
    tokens: Vec<Spanned>,
    pos: usize,
    src_len: usize,
    errors: Vec<SpecError>,
    draft: Draft,
}

type Parsed<T> = Result<T, SpecError>;

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos).map(|t| &t.token)
    }

    fn here(&self) -> Span {
        self.tokens
            .get(self.pos)
            .map_or(self.src_len..self.src_len, |t| t.span.clone())
    }

    fn previous_end(&self) -> usize {
        self.pos
            .checked_sub(1)
            .map_or(0, |p| self.tokens[p].span.end)
    }

    fn found(&self) -> String {
        self.peek()
            .map_or("the end of the file".to_string(), |t| t.to_string())
    }

    fn error_here(&self, message: String) -> SpecError {
        let kind = match self.peek() {
            Some(Token::Invalid(_)) => SpecErrorKind::InvalidCharacter,
            _ => SpecErrorKind::Syntax,
        };
        SpecError::new(kind, self.here(), message)
    }

    fn is_word(&self, word: &str) -> bool {
        matches!(self.peek(), Some(Token::Ident(w)) if w == word)
    }

    fn is_symbol(&self, symbol: &str) -> bool {
        matches!(self.peek(), Some(Token::Symbol(s)) if *s == symbol)
    }

    fn expect_symbol(&mut self, symbol: &str, context: &str) -> Parsed<Span> {
        if self.is_symbol(symbol) {
            self.pos += 1;
            Ok(self.tokens[self.pos - 1].span.clone())
        } else {
            Err(self.error_here(format!(
                "expected `{symbol}` {context}, found {}",
                self.found()
            )))
        }
    }

    /// Skips to the next item keyword after an error in the item that began at `start`.
    fn recover(&mut self, start: usize) {
        if self.pos == start {
            self.pos += 1;
        }
        while let Some(t) = self.peek() {
            if matches!(t, Token::Ident(w) if ITEM_KEYWORDS.contains(&w.as_str())) {
                break;
            }
            self.pos += 1;
        }
    }

    /// SpecFile ::= Item*
    fn spec_file(&mut self) {
        while self.pos < self.tokens.len() {
            let start = self.pos;
            if let Err(e) = self.item() {
                if let Some(Token::Ident(word)) = self.tokens.get(start).map(|t| &t.token) {
                    self.draft.attempted.push(word.clone());
                }
                self.errors.push(e);
                self.recover(start);
            }
        }
    }

    /// Item ::= System | Workspace | Region | Obstacle | Init | Spec
    fn item(&mut self) -> Parsed<()> {
        let start = self.here();
        let word = match self.peek() {
            Some(Token::Ident(w)) if ITEM_KEYWORDS.contains(&w.as_str()) => w.clone(),
            _ => {
                return Err(self
                    .error_here(format!("expected an item, found {}", self.found()))
                    .with_help(
                        "a spec file is a list of items: system, workspace, region, obstacle, init, spec",
                    ))
            }
        };
        self.pos += 1;
        match word.as_str() {
            "system" => self.system(start),
            "workspace" => {
                let set = self.set()?;
                if self.draft.workspace.is_some() {
                    self.errors.push(repeated("workspace", start));
                    return Ok(());
                }
                self.draft.workspace = Some(set);
                Ok(())
            }
            "region" | "obstacle" => self.region(word == "obstacle"),
            "init" => {
                let (values, span) = self.vector()?;
                if self.draft.init.is_some() {
                    self.errors.push(repeated("init", start));
                    return Ok(());
                }
                self.draft.init = Some((values, span));
                Ok(())
            }
            _ => {
                let parsed = ltl::parse_tokens(&self.tokens, &mut self.pos, self.src_len)?;
                if self.draft.spec.is_some() {
                    self.errors.push(
                        repeated("spec", start)
                            .with_help("join several tasks with `&` in one `spec`"),
                    );
                    return Ok(());
                }
                self.draft.spec = Some(parsed);
                Ok(())
            }
        }
    }

    /// System ::= 'system' '{' SystemField* '}'
    fn system(&mut self, start: Span) -> Parsed<()> {
        self.expect_symbol("{", "after `system`")?;
        let mut draft = SystemDraft::default();
        while !self.is_symbol("}") {
            let field_span = self.here();
            let field = match self.peek() {
                Some(Token::Ident(w))
                    if ["dims", "order", "input", "period"].contains(&w.as_str()) =>
                {
                    w.clone()
                }
                _ => return Err(self
                    .error_here(format!(
                        "expected a system field or `}}`, found {}",
                        self.found()
                    ))
                    .with_help(
                        "system fields are `dims N`, `order N`, `input SET` and `period SECONDS`",
                    )),
            };
            self.pos += 1;
            let duplicate = match field.as_str() {
                "dims" => draft.dims.replace(self.count()?).is_some(),
                "order" => draft.order.replace(self.count()?).is_some(),
                "input" => draft.input.replace(self.set()?).is_some(),
                _ => {
                    let (period, span) = self.number()?;
                    if period.is_finite() && period <= 0.0 {
                        self.errors.push(SpecError::new(
                            SpecErrorKind::NonFinite,
                            span.clone(),
                            "the period must be positive",
                        ));
                    }
                    draft.period.replace((period, span)).is_some()
                }
            };
            if duplicate {
                self.errors.push(repeated(&field, field_span));
            }
        }
        self.pos += 1;
        if self.draft.system.is_some() {
            self.errors.push(repeated("system", start));
            return Ok(());
        }
        self.draft.system = Some((start, draft));
        Ok(())
    }

    /// Region ::= 'region' Name '=' Set; Obstacle ::= 'obstacle' Name '=' Set
    fn region(&mut self, obstacle: bool) -> Parsed<()> {
        let span = self.here();
        let name = match self.peek() {
            Some(Token::Ident(w))
                if KEYWORDS.contains(&w.as_str()) || FORMULA_WORDS.contains(&w.as_str()) =>
            {
                return Err(SpecError::new(
                    SpecErrorKind::Syntax,
                    span,
                    format!("`{w}` is a keyword and cannot name a region"),
                )
                .with_help("choose another name, such as `goal_0`"))
            }
            Some(Token::Ident(w)) => w.clone(),
            _ => {
                return Err(self.error_here(format!(
                    "expected a name after `{}`, found {}",
                    if obstacle { "obstacle" } else { "region" },
                    self.found()
                )))
            }
        };
        self.pos += 1;
        self.expect_symbol("=", "after the name")?;
        let set = self.set()?;
        self.draft.regions.push((name, span, set, obstacle));
        Ok(())
    }

    /// Set ::= Box | Polytope
    fn set(&mut self) -> Parsed<SetAst> {
        let start = self.here().start;
        let shape = if self.is_word("box") {
            self.pos += 1;
            Shape::Box(self.box_factors()?)
        } else if self.is_word("polytope") {
            self.pos += 1;
            self.polytope(start)?
        } else {
            return Err(self
                .error_here(format!(
                    "expected `box` or `polytope`, found {}",
                    self.found()
                ))
                .with_help("write a box as `box [lo, hi] x [lo, hi]` or `box [lo, hi]^d`"));
        };
        Ok(SetAst {
            shape,
            span: start..self.previous_end(),
        })
    }

    /// Box ::= 'box' Factor ( 'x' Factor )*; Factor ::= Interval ( '^' Integer )?
    fn box_factors(&mut self) -> Parsed<BoxRegion> {
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        loop {
            let (a, b) = self.interval()?;
            let repeat = if self.is_symbol("^") {
                self.pos += 1;
                self.count()?.0
            } else {
                1
            };
            for _ in 0..repeat {
                lo.push(a);
                hi.push(b);
            }
            if self.is_word(PRODUCT_WORD) {
                self.pos += 1;
            } else {
                return Ok(BoxRegion::new(lo, hi));
            }
        }
    }

    /// Interval ::= '[' Number ',' Number ']'
    fn interval(&mut self) -> Parsed<(f64, f64)> {
        let start = self.expect_symbol("[", "to open an interval")?.start;
        let (lo, _) = self.number()?;
        self.expect_symbol(",", "between the bounds of an interval")?;
        let (hi, _) = self.number()?;
        let end = self.expect_symbol("]", "to close the interval")?.end;
        if lo > hi {
            self.errors.push(
                SpecError::new(
                    SpecErrorKind::InvertedBox,
                    start..end,
                    format!("empty interval: lower bound {lo} exceeds upper bound {hi}"),
                )
                .with_help(format!("write it as [{hi}, {lo}]")),
            );
        }
        Ok((lo, hi))
    }

    /// Polytope ::= 'polytope' '{' Halfspace ( ';' Halfspace )* ';'? '}'
    fn polytope(&mut self, start: usize) -> Parsed<Shape> {
        self.expect_symbol("{", "after `polytope`")?;
        let mut p = Polytope {
            h: Vec::new(),
            k: Vec::new(),
        };
        loop {
            // Halfspace ::= Vector '<=' Number
            let (row, span) = self.vector()?;
            if let Some(first) = p.h.first() {
                if first.len() != row.len() {
                    self.errors.push(SpecError::new(
                        SpecErrorKind::DimensionMismatch,
                        span,
                        format!(
                            "this row has {} entries, the first row has {}",
                            row.len(),
                            first.len()
                        ),
                    ));
                }
            }
            self.expect_symbol("<=", "after a halfspace's normal vector")?;
            let (k, _) = self.number()?;
            p.h.push(row);
            p.k.push(k);
            if self.is_symbol(";") {
                self.pos += 1;
            }
            if self.is_symbol("}") {
                self.pos += 1;
                break;
            }
        }
        let span = start..self.previous_end();
        let dims = p.dims();
        let shape = Shape::from_polytope(p);
        match &shape {
            Shape::Box(b) if b.is_empty() => self.errors.push(SpecError::new(
                SpecErrorKind::EmptyOrUnbounded,
                span,
                "this polytope is empty: some axis has its lower bound above its upper bound",
            )),
            Shape::Polytope(p) if p.h.len() <= dims => self.errors.push(SpecError::new(
                SpecErrorKind::EmptyOrUnbounded,
                span,
                format!(
                    "a polytope in {dims} dimensions needs at least {} halfspaces to be bounded",
                    dims + 1
                ),
            )),
            _ => {}
        }
        Ok(shape)
    }

    /// Vector ::= '[' Number ( ',' Number )* ']'
    fn vector(&mut self) -> Parsed<(Vec<f64>, Span)> {
        if self.is_symbol("[]") {
            return Err(self.error_here("a vector needs at least one number".into()));
        }
        let start = self.expect_symbol("[", "to open a vector")?.start;
        let mut values = vec![self.number()?.0];
        while self.is_symbol(",") {
            self.pos += 1;
            values.push(self.number()?.0);
        }
        let end = self.expect_symbol("]", "to close the vector")?.end;
        Ok((values, start..end))
    }

    /// A finite number; a non-finite one is reported and parsing goes on.
    fn number(&mut self) -> Parsed<(f64, Span)> {
        let span = self.here();
        match self.peek().cloned() {
            Some(Token::Number(x)) => {
                self.pos += 1;
                if !x.is_finite() {
                    self.errors.push(
                        SpecError::new(
                            SpecErrorKind::NonFinite,
                            span.clone(),
                            "number out of range: it does not fit in a finite double",
                        )
                        .with_help("numbers must be finite, between about -1.8e308 and 1.8e308"),
                    );
                }
                Ok((x, span))
            }
            Some(Token::Ident(w))
                if ["inf", "nan", "NaN", "infinity", "Inf"].contains(&w.as_str()) =>
            {
                self.pos += 1;
                self.errors.push(SpecError::new(
                    SpecErrorKind::NonFinite,
                    span.clone(),
                    format!("`{w}` is not a finite number"),
                ));
                Ok((f64::NAN, span))
            }
            _ => Err(self.error_here(format!("expected a number, found {}", self.found()))),
        }
    }

    /// A positive integer count (`dims`, `order`, exponent).
    fn count(&mut self) -> Parsed<(usize, Span)> {
        let (x, span) = self.number()?;
        if x.fract() != 0.0 || !(1.0..=MAX_COUNT).contains(&x) {
            return Err(SpecError::new(
                SpecErrorKind::BadInteger,
                span,
                format!("expected a whole number from 1 to {MAX_COUNT}, found {x}"),
            ));
        }
        Ok((x as usize, span))
    }

    /// Semantic checks; returns the problem when all required parts are present.
    fn check(&mut self) -> Option<Problem> {
        let end = self.src_len..self.src_len;
        let draft = std::mem::take(&mut self.draft);
        // An item that failed to parse has been reported; it is not also "missing".
        let attempted = draft.attempted.clone();
        let missing = |what: &str, example: &str| {
            (!attempted.iter().any(|a| a == what)).then(|| {
                SpecError::new(
                    SpecErrorKind::MissingOrRepeated,
                    end.clone(),
                    format!("missing `{what}`"),
                )
                .with_help(format!("add a line such as `{example}`"))
            })
        };
        let mut errors = Vec::new();
        let Some((system_span, system)) = draft.system else {
            self.errors.extend(missing(
                "system",
                "system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }",
            ));
            return None;
        };
        let (dims, order) = match (system.dims, system.order) {
            (Some((d, _)), Some((r, _))) => (d, r),
            (d, r) => {
                for (value, field) in [(d.is_none(), "dims"), (r.is_none(), "order")] {
                    if value {
                        errors.push(
                            SpecError::new(
                                SpecErrorKind::MissingOrRepeated,
                                system_span.clone(),
                                format!("`system` lacks `{field}`"),
                            )
                            .with_help(format!("add `{field} N` inside the braces")),
                        );
                    }
                }
                self.errors.extend(errors);
                return None;
            }
        };
        let check_dims = |set: &SetAst, what: &str, errors: &mut Vec<SpecError>| {
            if set.shape.dims() != dims {
                errors.push(SpecError::new(
                    SpecErrorKind::DimensionMismatch,
                    set.span.clone(),
                    format!(
                        "{what} has {} dimensions, the system has dims {dims}",
                        set.shape.dims()
                    ),
                ));
            }
        };
        let input = match system.input {
            Some(set) => {
                check_dims(&set, "the input set", &mut errors);
                Some(set.shape)
            }
            None => {
                errors.push(
                    SpecError::new(
                        SpecErrorKind::MissingOrRepeated,
                        system_span.clone(),
                        "`system` lacks `input`",
                    )
                    .with_help(format!("add `input box [-1, 1]^{dims}` inside the braces")),
                );
                None
            }
        };
        let workspace = match draft.workspace {
            Some(set) => {
                check_dims(&set, "the workspace", &mut errors);
                Some(set.shape)
            }
            None => {
                errors.extend(missing(
                    "workspace",
                    &format!("workspace box [-10, 10]^{dims}"),
                ));
                None
            }
        };
        let mut regions = Vec::new();
        let mut obstacles = Vec::new();
        let mut declared = std::collections::HashSet::new();
        for (name, span, set, obstacle) in draft.regions {
            check_dims(&set, &format!("`{name}`"), &mut errors);
            if !declared.insert(name.clone()) {
                errors.push(
                    SpecError::new(
                        SpecErrorKind::DuplicateName,
                        span,
                        format!("`{name}` is declared twice"),
                    )
                    .with_help("region and obstacle names must be unique"),
                );
                continue;
            }
            let region = Region {
                name,
                shape: set.shape,
            };
            if obstacle {
                obstacles.push(region);
            } else {
                regions.push(region);
            }
        }
        let init = match draft.init {
            Some((values, span)) => {
                if values.len() == dims {
                    let mut state = values;
                    state.resize(dims * order, 0.0);
                    Some(state)
                } else if values.len() == dims * order {
                    Some(values)
                } else {
                    errors.push(
                        SpecError::new(
                            SpecErrorKind::DimensionMismatch,
                            span,
                            format!("init has {} entries; expected {dims} (a position at rest) or {} (the full state)", values.len(), dims * order),
                        ),
                    );
                    None
                }
            }
            None => {
                errors.extend(missing(
                    "init",
                    &format!("init [{}]", vec!["0"; dims].join(", ")),
                ));
                None
            }
        };
        let mut problem = Problem {
            dims,
            order,
            input: input.unwrap_or(Shape::Box(BoxRegion::new(vec![], vec![]))),
            period: system.period.map(|(p, _)| p),
            workspace: workspace.unwrap_or(Shape::Box(BoxRegion::new(vec![], vec![]))),
            regions,
            obstacles,
            init: init.unwrap_or_default(),
            formula: Formula::True,
            timed: vec![],
        };
        if let Some(spec) = draft.spec {
            errors.extend(problem.unknown_atoms(&spec.atoms));
            problem.formula = spec.formula;
            problem.timed = spec.timed.into_iter().map(|(t, _)| t).collect();
        }
        let complete = errors
            .iter()
            .all(|e| e.kind != SpecErrorKind::MissingOrRepeated)
            && problem.init.len() == dims * order;
        self.errors.extend(errors);
        complete.then_some(problem)
    }
}

fn repeated(what: &str, span: Span) -> SpecError {
    SpecError::new(
        SpecErrorKind::MissingOrRepeated,
        span,
        format!("`{what}` given more than once"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors(src: &str) -> Vec<(SpecErrorKind, String)> {
        match parse("t.spec", src) {
            Ok(_) => vec![],
            Err(e) => e
                .errors
                .iter()
                .map(|e| (e.kind, src[e.span.clone()].to_string()))
                .collect(),
        }
    }

    const SYSTEM: &str = "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\n";

    #[test]
    fn a_full_problem_parses() {
        let src = format!(
            "{SYSTEM}workspace box [-10, 10]^2\nregion home = box [-0.5, 0.5] x [-0.5, 0.5]\n\
             obstacle wall = polytope {{ [1, 0] <= 2; [-1, 0] <= -1; [0, 1] <= 8; [0, -1] <= 10 }}\n\
             init [0, 0]\nspec G F home & G !wall"
        );
        let p = parse("t.spec", &src).unwrap();
        assert_eq!(
            p.obstacles[0].shape,
            Shape::Box(BoxRegion::new(vec![1.0, -10.0], vec![2.0, 8.0]))
        );
        assert_eq!(p.init, vec![0.0; 4]);
        assert_eq!(p.period, Some(0.05));
    }

    #[test]
    fn every_error_is_reported() {
        let src = format!(
            "{SYSTEM}workspace box [-10, 10]^3\nregion a = box [2, 1]^2\nregion a = box [0, 1]^2\n\
             region b = box [0, 1e400]^2\ninit [0, 0, 0]\nspec F c & G F a"
        );
        let found = errors(&src);
        let kinds: Vec<SpecErrorKind> = found.iter().map(|e| e.0).collect();
        assert_eq!(
            kinds,
            vec![
                SpecErrorKind::DimensionMismatch,
                SpecErrorKind::InvertedBox,
                SpecErrorKind::DuplicateName,
                SpecErrorKind::NonFinite,
                SpecErrorKind::DimensionMismatch,
                SpecErrorKind::UnknownRegion,
            ],
            "{found:?}"
        );
        assert_eq!(found[1].1, "[2, 1]");
        assert_eq!(found[5].1, "c");
    }

    #[test]
    fn syntax_errors_recover_at_the_next_item() {
        let src = format!(
            "{SYSTEM}workspace box [-10, 10]^2\nregion = box [0, 1]^2\nregion b box\ninit [0, 0]\n"
        );
        let found = errors(&src);
        assert_eq!(found.len(), 2, "{found:?}");
        assert_eq!(found[0].1, "=");
        assert_eq!(found[1].1, "box");
    }

    #[test]
    fn missing_items_are_named() {
        let found = errors(SYSTEM);
        assert!(found
            .iter()
            .all(|e| e.0 == SpecErrorKind::MissingOrRepeated));
        assert_eq!(found.len(), 2);
    }
}
