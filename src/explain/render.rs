//! Strategy and counter-strategy files a person can read: DOT labels with integers as
//! `room=1` and goals and assumptions by formula and line (an assumption only where the
//! spec has `[ENV_LIVENESS]`), and JSON with each node's declared values beside its
//! bits when the spec has integer variables.

use crate::game::{CounterStrategy, Strategy};
use crate::spec::readable::Readable;
use std::fmt::Write as _;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// Graphviz DOT of a strategy: one box per node with its values and the goal pursued.
pub fn strategy_dot(s: &Strategy, r: &Readable) -> String {
    let mut out = String::from("digraph strategy {\n  node [shape=box, fontsize=10];\n");
    for (i, n) in s.nodes.iter().enumerate() {
        let init = if s.initial.contains(&(i as u32)) {
            ", penwidth=2"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  n{i} [label=\"{i}: towards {}\\n{}\"{init}];",
            escape(&r.goal(n.rank)),
            escape(&Readable::label(&r.values(&n.state)))
        );
        for t in &n.trans {
            let _ = writeln!(out, "  n{i} -> n{t};");
        }
    }
    out.push_str("}\n");
    out
}

/// Graphviz DOT of a counter-strategy; dead ends red and octagonal.
pub fn counter_dot(c: &CounterStrategy, r: &Readable) -> String {
    let mut out = String::from("digraph counterstrategy {\n  node [shape=box, fontsize=10];\n");
    for (i, n) in c.nodes.iter().enumerate() {
        let mut style = String::new();
        if n.dead_end {
            style.push_str(", shape=octagon, color=red");
        }
        if c.initial.contains(&(i as u32)) {
            style.push_str(", penwidth=2");
        }
        let head = if n.dead_end {
            format!("{i}: DEAD END, the system has no legal reply")
        } else {
            let assumption = r
                .assumption(n.assumption)
                .map(|a| format!("\\nkeeping {}", escape(&a)))
                .unwrap_or_default();
            format!("{i}: blocking {}{assumption}", escape(&r.goal(n.guarantee)))
        };
        let _ = writeln!(
            out,
            "  n{i} [label=\"{head}\\n{}\"{style}];",
            escape(&Readable::label(&r.values(&n.state)))
        );
        for t in &n.trans {
            let _ = writeln!(out, "  n{i} -> n{t};");
        }
    }
    out.push_str("}\n");
    out
}

/// `json` (a strategy or counter-strategy document) with each node's declared values
/// as `values` when `with_values`; unchanged otherwise.
fn add_values(json: String, r: &Readable, with_values: bool) -> String {
    if !with_values {
        return json;
    }
    let Ok(mut doc) = serde_json::from_str::<serde_json::Value>(&json) else {
        return json;
    };
    if let Some(nodes) = doc.get_mut("nodes").and_then(|n| n.as_object_mut()) {
        for node in nodes.values_mut() {
            let bits: Vec<u8> = node["state"]
                .as_array()
                .map(|a| a.iter().map(|b| b.as_u64().unwrap_or(0) as u8).collect())
                .unwrap_or_default();
            node["values"] = Readable::json(&r.values(&bits));
        }
    }
    serde_json::to_string_pretty(&doc).unwrap_or(json)
}

/// The strategy's JSON (Slugs' shape), with `values` per node when `ints`.
pub fn strategy_json(s: &Strategy, r: &Readable, ints: bool) -> String {
    add_values(s.to_json(), r, ints)
}

/// The counter-strategy's JSON, with `values` per node when `ints`.
pub fn counter_json(c: &CounterStrategy, r: &Readable, ints: bool) -> String {
    add_values(c.to_json(), r, ints)
}
