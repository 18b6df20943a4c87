//! HOA v1 and DOT output.

use std::io::{self, Write};

use super::{Automaton, Cube};

fn deterministic(a: &Automaton) -> bool {
    a.edges.iter().all(|out| {
        out.iter()
            .enumerate()
            .all(|(i, e)| out[i + 1..].iter().all(|f| e.guard.and(&f.guard).is_none()))
    })
}

/// Writes the automaton in the Hanoi Omega-Automata format, version 1.
///
/// Output is deterministic: states are numbered breadth-first from the initial
/// state, propositions are sorted, and `properties:` lists only what is known
/// by construction (`trans-labels explicit-labels`, the acceptance placement)
/// or checked here (`deterministic`).
///
/// # References
/// T. Babiak et al., "The Hanoi Omega-Automata Format", CAV 2015.
pub fn write_hoa(a: &Automaton, name: Option<&str>, out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "HOA: v1")?;
    if let Some(name) = name {
        writeln!(out, "name: \"{}\"", escape(name))?;
    }
    writeln!(out, "States: {}", a.state_count())?;
    writeln!(out, "Start: {}", a.initial)?;
    write!(out, "AP: {}", a.propositions.len())?;
    for p in &a.propositions {
        write!(out, " \"{}\"", escape(p))?;
    }
    writeln!(out)?;
    let state_based = a.accepting_states.is_some();
    let sets = if state_based { 1 } else { a.acceptance_sets };
    match sets {
        0 => writeln!(out, "acc-name: all\nAcceptance: 0 t")?,
        1 => writeln!(out, "acc-name: Buchi\nAcceptance: 1 Inf(0)")?,
        k => {
            let terms: Vec<String> = (0..k).map(|s| format!("Inf({s})")).collect();
            writeln!(
                out,
                "acc-name: generalized-Buchi {k}\nAcceptance: {k} {}",
                terms.join("&")
            )?;
        }
    }
    let mut properties = vec!["trans-labels", "explicit-labels"];
    properties.push(if state_based {
        "state-acc"
    } else {
        "trans-acc"
    });
    if deterministic(a) {
        properties.push("deterministic");
    }
    writeln!(out, "properties: {}", properties.join(" "))?;
    writeln!(out, "--BODY--")?;
    for (q, edges) in a.edges.iter().enumerate() {
        write!(out, "State: {q}")?;
        if let Some(acc) = &a.accepting_states {
            if acc[q] {
                write!(out, " {{0}}")?;
            }
        }
        writeln!(out)?;
        for e in edges {
            write!(out, "[{}] {}", e.guard, e.target)?;
            if !e.marks.is_empty() {
                let marks: Vec<String> = e.marks.iter().map(|m| m.to_string()).collect();
                write!(out, " {{{}}}", marks.join(" "))?;
            }
            writeln!(out)?;
        }
    }
    writeln!(out, "--END--")
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn guard_text(a: &Automaton, guard: &Cube) -> String {
    if guard.is_top() {
        return "true".to_string();
    }
    guard
        .literals()
        .iter()
        .map(|&(p, positive)| {
            format!(
                "{}{}",
                if positive { "" } else { "!" },
                a.propositions[p as usize]
            )
        })
        .collect::<Vec<_>>()
        .join(" & ")
}

/// Writes the automaton as a Graphviz digraph, guards spelled with names.
pub fn write_dot(a: &Automaton, out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "digraph automaton {{")?;
    writeln!(out, "  rankdir=LR;")?;
    writeln!(out, "  start [shape=point];")?;
    for q in 0..a.state_count() {
        let accepting = a.accepting_states.as_ref().is_some_and(|acc| acc[q]);
        let shape = if accepting { "doublecircle" } else { "circle" };
        writeln!(out, "  {q} [shape={shape}];")?;
    }
    writeln!(out, "  start -> {};", a.initial)?;
    for (q, edges) in a.edges.iter().enumerate() {
        for e in edges {
            let mut label = guard_text(a, &e.guard);
            if !e.marks.is_empty() {
                let marks: Vec<String> = e.marks.iter().map(|m| m.to_string()).collect();
                label.push_str(&format!(" {{{}}}", marks.join(",")));
            }
            writeln!(out, "  {q} -> {} [label=\"{}\"];", e.target, escape(&label))?;
        }
    }
    writeln!(out, "}}")
}
