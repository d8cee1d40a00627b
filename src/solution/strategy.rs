//! Explicit strategies (Mealy machines for the system) and counter-strategies (for the
//! environment), with JSON in the shape of Slugs' `--explicitStrategy --jsonOutput` and DOT.

use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One node of a system strategy: a full valuation and the guarantee pursued (`rank`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StrategyNode {
    /// The guarantee the system is working towards in this node (memory).
    pub rank: u32,
    /// Values of all variables (0/1), in `Strategy::variables` order.
    pub state: Vec<u8>,
    /// Successor nodes: one for every environment move allowed here.
    pub trans: Vec<u32>,
}

/// A winning system strategy: from every node, one successor per allowed environment move.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Strategy {
    /// Variable names (environment first, then system).
    pub variables: Vec<String>,
    /// The nodes; ids are indices.
    pub nodes: Vec<StrategyNode>,
    /// The initial nodes (Slugs lists them first; we also name them).
    pub initial: Vec<u32>,
}

/// One node of a counter-strategy.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CounterNode {
    /// Values of the variables (0/1): all of them, or only the environment's in a dead end.
    pub state: Vec<u8>,
    /// The assumption the environment is currently fulfilling (memory).
    pub assumption: u32,
    /// The guarantee the environment is blocking (memory).
    pub guarantee: u32,
    /// A dead end (the paper's Q_n.o.t.): the environment has moved to inputs for which
    /// the system has no legal reply. Only the environment values are in `state`.
    pub dead_end: bool,
    /// The environment's move from here (its next inputs), absent in dead ends.
    pub env_move: Option<Vec<u8>>,
    /// Successors: one for every system reply that is legal after `env_move`.
    pub trans: Vec<u32>,
}

/// A winning environment strategy: a witness that the spec is unrealizable.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CounterStrategy {
    /// Variable names (environment first, then system).
    pub variables: Vec<String>,
    /// Number of environment variables (the first ones of `variables`).
    pub n_env: usize,
    /// The nodes; ids are indices.
    pub nodes: Vec<CounterNode>,
    /// The initial nodes.
    pub initial: Vec<u32>,
}

#[derive(Serialize)]
struct SlugsJson<'a, N: Serialize> {
    version: u32,
    slugs: &'static str,
    variables: &'a [String],
    initial: &'a [u32],
    #[serde(skip_serializing_if = "Option::is_none")]
    n_env: Option<usize>,
    nodes: NodeMap<'a, N>,
}

/// The `nodes` object keyed by node id, in id order (as Slugs writes it).
struct NodeMap<'a, N>(&'a [N]);

impl<N: Serialize> Serialize for NodeMap<'_, N> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_map(self.0.iter().enumerate().map(|(i, n)| (i.to_string(), n)))
    }
}

/// Writes a strategy-shaped document as pretty JSON.
fn slugs_json<N: Serialize>(
    variables: &[String],
    initial: &[u32],
    n_env: Option<usize>,
    nodes: &[N],
) -> String {
    let doc = SlugsJson {
        version: 0,
        slugs: "0.0.1",
        variables,
        initial,
        n_env,
        nodes: NodeMap(nodes),
    };
    // Serializing plain structs of strings and integers into a String cannot fail.
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

/// The nodes of a `nodes` object keyed by id, in id order.
fn numbered<N>(nodes: std::collections::BTreeMap<String, N>) -> Result<Vec<N>, serde_json::Error> {
    let mut out: Vec<(u32, N)> = Vec::with_capacity(nodes.len());
    for (k, n) in nodes {
        let id: u32 = k
            .parse()
            .map_err(|_| serde::de::Error::custom(format!("node key '{k}' is not a number")))?;
        out.push((id, n));
    }
    out.sort_by_key(|(i, _)| *i);
    Ok(out.into_iter().map(|(_, n)| n).collect())
}

/// Renders `[0,1]`-style state vectors as `a=1 b=0` for labels.
fn label(vars: &[String], state: &[u8]) -> String {
    let mut s = String::new();
    for (v, b) in vars.iter().zip(state) {
        if *b == 1 {
            if !s.is_empty() {
                s.push(' ');
            }
            s.push_str(v);
        }
    }
    if s.is_empty() {
        s.push_str("(all false)");
    }
    s
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

impl Strategy {
    /// JSON in Slugs' `--explicitStrategy --jsonOutput` shape (`version`, `slugs`,
    /// `variables`, `nodes` keyed by id with `rank`, `state`, `trans`), plus `initial`.
    pub fn to_json(&self) -> String {
        slugs_json(&self.variables, &self.initial, None, &self.nodes)
    }

    /// Reads the JSON written by [`Strategy::to_json`] (or by Slugs, whose files have no
    /// `initial`: then no node is marked initial).
    pub fn from_json(text: &str) -> Result<Strategy, serde_json::Error> {
        #[derive(Deserialize)]
        struct Doc {
            variables: Vec<String>,
            #[serde(default)]
            initial: Vec<u32>,
            nodes: std::collections::BTreeMap<String, StrategyNode>,
        }
        let doc: Doc = serde_json::from_str(text)?;
        Ok(Strategy {
            variables: doc.variables,
            initial: doc.initial,
            nodes: numbered(doc.nodes)?,
        })
    }

    /// Graphviz DOT: one box per node labelled with the true variables and the rank.
    pub fn to_dot(&self) -> String {
        self.to_dot_with(&|i, n| {
            format!(
                "{i} (goal {})\n{}",
                n.rank,
                label(&self.variables, &n.state)
            )
        })
    }

    /// Graphviz DOT with each node's label (unescaped text; `\n` breaks a line)
    /// given by `label(id, node)`; initial nodes drawn bold.
    pub fn to_dot_with(&self, label: &dyn Fn(usize, &StrategyNode) -> String) -> String {
        let mut s = String::from("digraph strategy {\n  node [shape=box, fontsize=10];\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let init = if self.initial.contains(&(i as u32)) {
                ", penwidth=2"
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "  n{i} [label=\"{}\"{init}];",
                escape(&label(i, n)).replace('\n', "\\n")
            );
            for t in &n.trans {
                let _ = writeln!(s, "  n{i} -> n{t};");
            }
        }
        s.push_str("}\n");
        s
    }
}

impl CounterStrategy {
    /// JSON: like the strategy's, with `assumption`, `guarantee`, `dead_end` and
    /// `env_move` per node and `n_env` at the top.
    pub fn to_json(&self) -> String {
        slugs_json(
            &self.variables,
            &self.initial,
            Some(self.n_env),
            &self.nodes,
        )
    }

    /// Reads the JSON written by [`CounterStrategy::to_json`] (extra fields per node,
    /// such as the readable `values`, are ignored).
    pub fn from_json(text: &str) -> Result<CounterStrategy, serde_json::Error> {
        #[derive(Deserialize)]
        struct Doc {
            variables: Vec<String>,
            n_env: usize,
            initial: Vec<u32>,
            nodes: std::collections::BTreeMap<String, CounterNode>,
        }
        let doc: Doc = serde_json::from_str(text)?;
        Ok(CounterStrategy {
            variables: doc.variables,
            n_env: doc.n_env,
            initial: doc.initial,
            nodes: numbered(doc.nodes)?,
        })
    }

    /// Graphviz DOT; dead ends are drawn red and octagonal.
    pub fn to_dot(&self) -> String {
        self.to_dot_with(&|i, n| {
            let vars = if n.dead_end {
                &self.variables[..self.n_env]
            } else {
                &self.variables[..]
            };
            format!(
                "{i} (assumption {}, blocking goal {}){}\n{}",
                n.assumption,
                n.guarantee,
                if n.dead_end { " DEAD END" } else { "" },
                label(vars, &n.state)
            )
        })
    }

    /// Graphviz DOT with each node's label (unescaped text; `\n` breaks a line)
    /// given by `label(id, node)`; dead ends red and octagonal, initial nodes bold.
    pub fn to_dot_with(&self, label: &dyn Fn(usize, &CounterNode) -> String) -> String {
        let mut s = String::from("digraph counterstrategy {\n  node [shape=box, fontsize=10];\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let mut style = String::new();
            if n.dead_end {
                style.push_str(", shape=octagon, color=red");
            }
            if self.initial.contains(&(i as u32)) {
                style.push_str(", penwidth=2");
            }
            let _ = writeln!(
                s,
                "  n{i} [label=\"{}\"{style}];",
                escape(&label(i, n)).replace('\n', "\\n")
            );
            for t in &n.trans {
                let _ = writeln!(s, "  n{i} -> n{t};");
            }
        }
        s.push_str("}\n");
        s
    }
}
