//! grammar/spec.ebnf is normative: every accept example parses, every reject
//! example fails at the position and with the message its `.expected` file
//! gives, and the EBNF's quoted terminals are exactly the lexer's.

use std::collections::BTreeSet;
use std::path::Path;

use chainsynth::spec;
use chainsynth::syntax::terminals;

fn examples(kind: &str) -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("grammar/examples")
        .join(kind);
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "spec"))
        .collect();
    files.sort();
    files
}

#[test]
fn accept_examples_parse() {
    let files = examples("accept");
    assert!(files.len() >= 10);
    for f in files {
        let src = std::fs::read_to_string(&f).unwrap();
        if let Err(e) = spec::parse(&f.display().to_string(), &src) {
            panic!("{} should parse:\n{}", f.display(), e.render_plain());
        }
    }
}

#[test]
fn reject_examples_fail_where_expected() {
    let files = examples("reject");
    assert!(files.len() >= 20);
    for f in files {
        let src = std::fs::read_to_string(&f).unwrap();
        let expected = std::fs::read_to_string(f.with_extension("expected")).unwrap();
        let expected = expected.trim();
        let (position, message) = expected.split_once(": ").expect("LINE:COLUMN: MESSAGE");
        let errors = match spec::parse("example", &src) {
            Ok(_) => panic!("{} should be rejected", f.display()),
            Err(e) => e,
        };
        let found = errors.errors.iter().any(|e| {
            let (line, column) = errors.line_column(e.span.start);
            format!("{line}:{column}") == position && e.message.contains(message)
        });
        assert!(
            found,
            "{}: expected `{expected}`, got:\n{}",
            f.display(),
            errors.render_plain()
        );
    }
}

/// The quoted terminals of the EBNF, leaving out the character-level
/// productions (Name, Integer, Number), whose quotes are characters.
fn ebnf_terminals() -> BTreeSet<String> {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("grammar/spec.ebnf"))
            .unwrap();
    let mut out = BTreeSet::new();
    let mut in_comment = false;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with("/*") {
            in_comment = !line.contains("*/");
            continue;
        }
        if in_comment {
            in_comment = !line.contains("*/");
            continue;
        }
        if ["Name ", "Integer ", "Number "]
            .iter()
            .any(|p| line.starts_with(p))
        {
            continue;
        }
        let mut rest = line;
        while let Some(start) = rest.find('\'') {
            let after = &rest[start + 1..];
            let end = after.find('\'').expect("closed quote");
            out.insert(after[..end].to_string());
            rest = &after[end + 1..];
        }
    }
    out
}

#[test]
fn ebnf_and_lexer_know_the_same_terminals() {
    let lexer: BTreeSet<String> = terminals().into_iter().map(str::to_string).collect();
    let grammar = ebnf_terminals();
    let only_grammar: Vec<_> = grammar.difference(&lexer).collect();
    let only_lexer: Vec<_> = lexer.difference(&grammar).collect();
    assert!(
        only_grammar.is_empty() && only_lexer.is_empty(),
        "only in the EBNF: {only_grammar:?}; only in the lexer: {only_lexer:?}"
    );
}
