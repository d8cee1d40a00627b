//! Strategy and counter-strategy files a person can read: DOT labels with integers as
//! `room=1` and goals and assumptions by formula and line (an assumption only where the
//! spec has `[ENV_LIVENESS]`), and JSON with each node's declared values beside its
//! bits when the spec has integer variables.

use crate::game::{CounterStrategy, Strategy};
use crate::spec::readable::Readable;

/// Graphviz DOT of a strategy: one box per node with its values and the goal pursued.
pub fn strategy_dot(s: &Strategy, r: &Readable) -> String {
    s.to_dot_with(&|i, n| {
        format!(
            "{i}: towards {}\n{}",
            r.goal(n.rank),
            Readable::label(&r.values(&n.state))
        )
    })
}

/// Graphviz DOT of a counter-strategy; dead ends red and octagonal.
pub fn counter_dot(c: &CounterStrategy, r: &Readable) -> String {
    c.to_dot_with(&|i, n| {
        let head = if n.dead_end {
            format!("{i}: DEAD END, the system has no legal reply")
        } else {
            let assumption = r
                .assumption(n.assumption)
                .map(|a| format!("\nkeeping {a}"))
                .unwrap_or_default();
            format!("{i}: blocking {}{assumption}", r.goal(n.guarantee))
        };
        format!("{head}\n{}", Readable::label(&r.values(&n.state)))
    })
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
