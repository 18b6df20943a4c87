//! Tokens, spans and diagnostics shared by the spec-file and LTL parsers; hands
//! a token stream with byte spans to `ltl::parse` and `spec::parse`.
//!
//! The lexer is built from nom combinators. Parsing proper is recursive descent
//! over the tokens, because it must recover after an error and report every
//! error of a file, which nom's combinators do not do well.

use std::fmt;
use std::ops::Range;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceSpan};
use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::character::complete::{char, satisfy};
use nom::combinator::{opt, recognize};
use nom::sequence::pair;
use nom::{IResult, Parser};

/// A byte range in the source text.
pub type Span = Range<usize>;

/// Item keywords of the spec language; reserved, never region names.
pub const KEYWORDS: &[&str] = &[
    "system",
    "dims",
    "order",
    "input",
    "period",
    "workspace",
    "region",
    "obstacle",
    "init",
    "spec",
    "box",
    "polytope",
];

/// Words that are operators or constants in formulas.
pub const FORMULA_WORDS: &[&str] = &[
    "true", "false", "G", "F", "X", "U", "R", "W", "M", "V", "xor",
];

/// Whether a word cannot name a region: a keyword, a formula word, or a
/// run-together operator such as `GF` (letters `F`, `G` and `X` only), which
/// the lexer splits into operators.
pub fn is_reserved(word: &str) -> bool {
    KEYWORDS.contains(&word)
        || FORMULA_WORDS.contains(&word)
        || (!word.is_empty() && word.chars().all(|c| matches!(c, 'F' | 'G' | 'X')))
}

/// Every punctuation and operator symbol the lexer knows, longest first.
pub const SYMBOLS: &[&str] = &[
    "<->", "<=>", "->", "=>", "&&", "||", "[]", "<>", "<=", "{", "}", "[", "]", "(", ")", ",", ";",
    "=", "^", "!", "~", "&", "|",
];

/// The contextual word that separates the factors of a box product.
pub const PRODUCT_WORD: &str = "x";

/// All terminals of the spec language: what `grammar/spec.ebnf` must quote.
pub fn terminals() -> Vec<&'static str> {
    let mut all: Vec<&str> = KEYWORDS
        .iter()
        .chain(FORMULA_WORDS)
        .chain(SYMBOLS)
        .copied()
        .collect();
    all.push(PRODUCT_WORD);
    all.sort_unstable();
    all.dedup();
    all
}

/// One lexical token.
#[derive(Clone, Debug, PartialEq)]
pub enum Token {
    /// A name: letters, digits and `_`, not starting with a digit.
    Ident(String),
    /// A decimal number (its value may be non-finite, checked by the parser).
    Number(f64),
    /// A punctuation or operator symbol from [`SYMBOLS`].
    Symbol(&'static str),
    /// A byte sequence that starts no token.
    Invalid(char),
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Ident(s) => write!(f, "`{s}`"),
            Token::Number(x) => write!(f, "number `{x}`"),
            Token::Symbol(s) => write!(f, "`{s}`"),
            Token::Invalid(c) => write!(f, "character {c:?}"),
        }
    }
}

/// A token with its byte span.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned {
    /// The token.
    pub token: Token,
    /// Where it stands in the source.
    pub span: Span,
}

fn ident(input: &str) -> IResult<&str, &str> {
    recognize(pair(
        satisfy(|c| c.is_ascii_alphabetic() || c == '_'),
        take_while(|c: char| c.is_ascii_alphanumeric() || c == '_'),
    ))
    .parse(input)
}

fn number(input: &str) -> IResult<&str, &str> {
    let digits = || take_while1(|c: char| c.is_ascii_digit());
    recognize((
        opt(alt((char('-'), char('+')))),
        alt((
            recognize((digits(), opt((char('.'), opt(digits()))))),
            recognize((char('.'), digits())),
        )),
        opt((
            alt((char('e'), char('E'))),
            opt(alt((char('-'), char('+')))),
            digits(),
        )),
    ))
    .parse(input)
}

fn symbol(input: &str) -> IResult<&str, &'static str> {
    for s in SYMBOLS {
        if let Ok((rest, _)) = tag::<&str, &str, nom::error::Error<&str>>(*s).parse(input) {
            return Ok((rest, s));
        }
    }
    Err(nom::Err::Error(nom::error::Error::new(
        input,
        nom::error::ErrorKind::Tag,
    )))
}

/// Splits `src` into tokens; comments run from `#` or `//` to the end of the line.
///
/// Run-together temporal operators (`GF`, `FG`, `GFG`: identifiers made only of
/// `F`, `G` and `X`) are split into one operator token per letter, as Spot does.
///
/// # Complexity
/// Linear in the length of `src`.
pub fn lex(src: &str) -> Vec<Spanned> {
    let mut tokens = Vec::new();
    let mut rest = src;
    loop {
        rest = rest.trim_start();
        if rest.starts_with('#') || rest.starts_with("//") {
            rest = rest.find('\n').map_or("", |i| &rest[i..]);
            continue;
        }
        let Some(first) = rest.chars().next() else {
            break;
        };
        let start = src.len() - rest.len();
        // A number may start with a sign, but `->` is the implication arrow.
        let signed_number = matches!(first, '-' | '+')
            && rest[1..].starts_with(|c: char| c.is_ascii_digit() || c == '.');
        if first.is_ascii_digit() || first == '.' || signed_number {
            if let Ok((next, text)) = number(rest) {
                let value = text.parse::<f64>().unwrap_or(f64::NAN);
                tokens.push(Spanned {
                    token: Token::Number(value),
                    span: start..start + text.len(),
                });
                rest = next;
                continue;
            }
        }
        if let Ok((next, text)) = ident(rest) {
            if text.len() > 1 && text.chars().all(|c| matches!(c, 'F' | 'G' | 'X')) {
                for (i, c) in text.char_indices() {
                    let word = FORMULA_WORDS
                        .iter()
                        .find(|w| w.len() == 1 && w.starts_with(c))
                        .expect("F, G and X are formula words");
                    tokens.push(Spanned {
                        token: Token::Ident((*word).to_string()),
                        span: start + i..start + i + 1,
                    });
                }
            } else {
                tokens.push(Spanned {
                    token: Token::Ident(text.to_string()),
                    span: start..start + text.len(),
                });
            }
            rest = next;
            continue;
        }
        if let Ok((next, s)) = symbol(rest) {
            tokens.push(Spanned {
                token: Token::Symbol(s),
                span: start..start + s.len(),
            });
            rest = next;
            continue;
        }
        tokens.push(Spanned {
            token: Token::Invalid(first),
            span: start..start + first.len_utf8(),
        });
        rest = &rest[first.len_utf8()..];
    }
    tokens
}

/// What went wrong in a spec file or formula.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecErrorKind {
    /// A character that starts no token, such as `@` in `region a @ box [0, 1]`.
    InvalidCharacter,
    /// A token where the grammar wants another, such as `region = box [0, 1]` (no name).
    Syntax,
    /// A number that is NaN, infinite or out of range, such as `1e400`.
    NonFinite,
    /// A count that must be a positive integer, such as `dims 1.5` or `order 0`.
    BadInteger,
    /// A box whose lower bound exceeds its upper bound, such as `box [3, 1]`.
    InvertedBox,
    /// A polytope with no point or no finite extent, such as `polytope { [1] <= -1; [-1] <= -1 }`.
    EmptyOrUnbounded,
    /// Sizes that disagree, such as `init [0, 0, 0]` in a 2-D system.
    DimensionMismatch,
    /// A region or obstacle name declared twice.
    DuplicateName,
    /// A proposition in the formula that names no region, such as `F goal_9`.
    UnknownRegion,
    /// An item that must appear once and is missing or repeated, such as a second `workspace`.
    MissingOrRepeated,
    /// The next operator `X`, which has no meaning on stutter-free words.
    NextOperator,
    /// A formula nested deeper than the parser allows.
    TooDeep,
    /// A formula that grows too large once `->`, `<->` and `xor` are expanded,
    /// such as a chain of twenty `xor`s (its negation normal form doubles per link).
    TooLarge,
    /// A JSON document that is malformed or does not follow the version-0 format.
    Json,
    /// A timed operator's interval that is empty, negative or not finite,
    /// such as `F[5, 1] goal`.
    BadInterval,
    /// A timed operator where it has no meaning here: inside another
    /// operator, such as `G (a -> F[0, 5] b)`, or where only untimed LTL is
    /// read (`translate`).
    TimedUnsupported,
}

/// One diagnostic: what, where, and how to fix it.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError {
    /// The class of error.
    pub kind: SpecErrorKind,
    /// Byte range of the offending text.
    pub span: Span,
    /// One-line message.
    pub message: String,
    /// A hint, when one helps.
    pub help: Option<String>,
}

impl SpecError {
    /// A diagnostic without a hint.
    pub fn new(kind: SpecErrorKind, span: Span, message: impl Into<String>) -> Self {
        SpecError {
            kind,
            span,
            message: message.into(),
            help: None,
        }
    }

    /// Adds a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
}

/// The message given when a formula uses `X`; DESIGN.md section 2 explains it.
pub const NEXT_REASON: &str = "the next operator X is not allowed: formulas are evaluated on the \
     stutter-free word of a continuous trajectory, where \"the next letter\" depends on how time \
     is sampled, so only stutter-invariant formulas have a meaning";

/// Every error found in one source, with the source for rendering.
#[derive(Clone, Debug)]
pub struct SpecErrors {
    /// The file name shown in diagnostics.
    pub name: String,
    /// The full source text.
    pub src: String,
    /// All errors, in source order.
    pub errors: Vec<SpecError>,
}

impl SpecErrors {
    /// Wraps errors for one named source, sorted by position.
    pub fn new(name: &str, src: &str, mut errors: Vec<SpecError>) -> Self {
        errors.sort_by_key(|e| (e.span.start, e.span.end));
        SpecErrors {
            name: name.to_string(),
            src: src.to_string(),
            errors,
        }
    }

    /// Line and column (both from 1) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        line_column(&self.src, offset)
    }

    /// Plain text, one line per error: `file:line:column: message (help: ...)`.
    pub fn render_plain(&self) -> String {
        let mut out = String::new();
        for e in &self.errors {
            let (line, column) = self.line_column(e.span.start);
            out.push_str(&format!("{}:{line}:{column}: {}", self.name, e.message));
            if let Some(help) = &e.help {
                out.push_str(&format!(" (help: {help})"));
            }
            out.push('\n');
        }
        out
    }
}

/// Line and column (both from 1, columns in characters) of a byte offset.
pub fn line_column(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let mut cut = offset;
    while !src.is_char_boundary(cut) {
        cut -= 1;
    }
    let before = &src[..cut];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.errors.first() {
            Some(e) => {
                let (line, column) = self.line_column(e.span.start);
                write!(f, "{}:{line}:{column}: {}", self.name, e.message)?;
                if self.errors.len() > 1 {
                    write!(f, " (and {} more errors)", self.errors.len() - 1)?;
                }
                Ok(())
            }
            None => write!(f, "{}: invalid input", self.name),
        }
    }
}

impl std::error::Error for SpecErrors {}

/// One error rendered on its own, for miette's `related` list.
#[derive(Debug)]
struct RelatedError {
    source: NamedSource<String>,
    error: SpecError,
    position: String,
}

impl fmt::Display for RelatedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.position, self.error.message)
    }
}

impl std::error::Error for RelatedError {}

impl Diagnostic for RelatedError {
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let span = SourceSpan::from(self.error.span.clone());
        Some(Box::new(std::iter::once(LabeledSpan::new_with_span(
            Some("here".to_string()),
            span,
        ))))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.error
            .help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
}

/// A renderable report of all errors of a source (each one underlined).
#[derive(Debug)]
pub struct SpecReport {
    summary: String,
    related: Vec<RelatedError>,
}

impl fmt::Display for SpecReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.summary)
    }
}

impl std::error::Error for SpecReport {}

impl Diagnostic for SpecReport {
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn Diagnostic> + 'a>> {
        Some(Box::new(self.related.iter().map(|r| r as &dyn Diagnostic)))
    }
}

impl SpecErrors {
    /// A miette diagnostic that lists every error with its underlined source.
    pub fn report(&self) -> SpecReport {
        let source = NamedSource::new(self.name.clone(), self.src.clone());
        let related = self
            .errors
            .iter()
            .map(|e| {
                let (line, column) = self.line_column(e.span.start);
                RelatedError {
                    source: source.clone(),
                    error: e.clone(),
                    position: format!("{}:{line}:{column}", self.name),
                }
            })
            .collect();
        let count = self.errors.len();
        SpecReport {
            summary: format!(
                "{} has {count} error{}",
                self.name,
                if count == 1 { "" } else { "s" }
            ),
            related,
        }
    }
}

/// The closest candidate to `name` by edit distance, if it is close enough to suggest.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<Token> {
        lex(src).into_iter().map(|t| t.token).collect()
    }

    #[test]
    fn lexes_numbers_arrows_and_run_together_operators() {
        assert_eq!(
            kinds("GF a -> -1.5e2"),
            vec![
                Token::Ident("G".into()),
                Token::Ident("F".into()),
                Token::Ident("a".into()),
                Token::Symbol("->"),
                Token::Number(-150.0),
            ]
        );
        assert_eq!(kinds("[]<>p"), kinds("[] <> p"));
        assert_eq!(
            kinds("# comment\n x // more"),
            vec![Token::Ident("x".into())]
        );
    }

    #[test]
    fn huge_numbers_lex_as_infinite() {
        assert_eq!(kinds("1e400"), vec![Token::Number(f64::INFINITY)]);
    }

    #[test]
    fn line_and_column_count_characters() {
        assert_eq!(line_column("ab\ncé d", 7), (2, 4));
    }

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(did_you_mean("goal_O", ["goal_0", "home"]), Some("goal_0"));
        assert_eq!(did_you_mean("zzz", ["goal_0", "home"]), None);
    }
}
