//! Valuations as a person reads them: integer variables as `room=1` instead of their
//! bits, booleans by name, and the liveness lines by formula and source line.

use super::{Origin, Spec};
use crate::logic::Player;

/// The text of the source line at `pos` in the file `text`, trimmed.
pub fn source_line(text: &str, pos: super::Pos) -> Option<&str> {
    text.lines()
        .nth((pos.line as usize).checked_sub(1)?)
        .map(str::trim)
}

/// Labels of at most this many variables name the false ones too (`!door_open`):
/// short enough to read whole, where "nothing true" would say less.
pub const SHOW_FALSE_UP_TO: usize = 4;

/// One declared variable's value in a valuation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Value {
    /// A boolean variable and its value.
    Bool(String, bool),
    /// An integer variable and its value (`min` plus its bits).
    Int(String, i64),
}

impl Value {
    /// The variable's name.
    pub fn name(&self) -> &str {
        match self {
            Value::Bool(n, _) | Value::Int(n, _) => n,
        }
    }

    /// As JSON: `true`/`false` or the number.
    pub fn json(&self) -> serde_json::Value {
        match self {
            Value::Bool(_, b) => serde_json::Value::Bool(*b),
            Value::Int(_, v) => serde_json::Value::from(*v),
        }
    }
}

/// A declared variable: a boolean at one bit position, or an integer over several.
#[derive(Clone, Debug)]
enum Declared {
    Bool(String, usize),
    Int {
        name: String,
        min: i64,
        bits: Vec<usize>,
    },
}

/// How to read valuations (`0/1` per bit, environment bits first) of one spec.
#[derive(Clone, Debug)]
pub struct Readable {
    declared: Vec<Declared>,
    /// How many declared variables are the environment's (they come first).
    n_env_declared: usize,
    n_env_bits: usize,
    goals: Vec<String>,
    assumptions: Vec<String>,
}

impl Readable {
    /// The reading of `spec`'s valuations; liveness lines are named as `goal N (line L:
    /// text)` with `source` the text of the file the lines came from, if known.
    pub fn new(spec: &Spec, source: Option<&str>) -> Readable {
        let mut bit_of_int = vec![None; spec.vocab.len()];
        for (k, int) in spec.ints.iter().enumerate() {
            for b in &int.bits {
                bit_of_int[b.index()] = Some(k);
            }
        }
        let mut declared = Vec::new();
        let mut n_env_declared = 0;
        let mut seen = vec![false; spec.ints.len()];
        for (id, var) in spec.vocab.iter() {
            match bit_of_int[id.index()] {
                None => declared.push(Declared::Bool(var.name.clone(), id.index())),
                Some(k) if !seen[k] => {
                    seen[k] = true;
                    let int = &spec.ints[k];
                    declared.push(Declared::Int {
                        name: int.name.clone(),
                        min: int.min,
                        bits: int.bits.iter().map(|b| b.index()).collect(),
                    });
                }
                Some(_) => continue,
            }
            if var.player == Player::Env {
                n_env_declared = declared.len();
            }
        }
        let name_lines = |lines: &[super::Line], what: &str| -> Vec<String> {
            lines
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let text = match l.origin {
                        Origin::Source(p) => source
                            .and_then(|s| source_line(s, p))
                            .map(|t| format!(" `{t}` (line {})", p.line)),
                        _ => None,
                    };
                    let text = text.unwrap_or_else(|| {
                        format!(
                            " `{}`",
                            super::write::infix_formula(&spec.arena, &spec.vocab, l.formula)
                        )
                    });
                    format!("{what} {}{text}", i + 1)
                })
                .collect()
        };
        Readable {
            declared,
            n_env_declared,
            n_env_bits: spec.vocab.n_env(),
            goals: name_lines(&spec.sys_liveness, "goal"),
            assumptions: name_lines(&spec.env_liveness, "assumption"),
        }
    }

    /// Number of environment bits (a dead end's valuation has only these).
    pub fn n_env_bits(&self) -> usize {
        self.n_env_bits
    }

    /// The declared variables' values in `state` (all bits, or only the environment's:
    /// then only the environment's variables).
    pub fn values(&self, state: &[u8]) -> Vec<Value> {
        let upto = if state.len() <= self.n_env_bits {
            self.n_env_declared
        } else {
            self.declared.len()
        };
        let bit = |i: usize| state.get(i).copied().unwrap_or(0) == 1;
        self.declared[..upto]
            .iter()
            .map(|d| match d {
                Declared::Bool(n, i) => Value::Bool(n.clone(), bit(*i)),
                Declared::Int { name, min, bits } => {
                    let v = bits
                        .iter()
                        .enumerate()
                        .filter(|(_, &b)| bit(b))
                        .fold(0i64, |acc, (k, _)| acc | (1i64 << k));
                    Value::Int(name.clone(), min + v)
                }
            })
            .collect()
    }

    /// The environment's part (`env`) or the system's part of [`Readable::values`].
    pub fn player_values(&self, state: &[u8], env: bool) -> Vec<Value> {
        let mut v = self.values(state);
        if env {
            v.truncate(self.n_env_declared);
        } else if v.len() > self.n_env_declared {
            v.drain(..self.n_env_declared);
        } else {
            v.clear();
        }
        v
    }

    /// A short label: true booleans by name and integers as `name=value`; with at most
    /// [`SHOW_FALSE_UP_TO`] variables, false booleans as `!name` too; `(all false)`
    /// when there is nothing to show.
    pub fn label(values: &[Value]) -> String {
        let all = values.len() <= SHOW_FALSE_UP_TO;
        let parts: Vec<String> = values
            .iter()
            .filter_map(|v| match v {
                Value::Bool(n, true) => Some(n.clone()),
                Value::Bool(n, false) => all.then(|| format!("!{n}")),
                Value::Int(n, x) => Some(format!("{n}={x}")),
            })
            .collect();
        if parts.is_empty() {
            "(all false)".into()
        } else {
            parts.join(" ")
        }
    }

    /// The values as a JSON object keyed by variable name.
    pub fn json(values: &[Value]) -> serde_json::Value {
        serde_json::Value::Object(
            values
                .iter()
                .map(|v| (v.name().to_string(), v.json()))
                .collect(),
        )
    }

    /// The name of guarantee `j` as solved (`goal 1 \`formula\` (line 14)`, counted
    /// from 1; the one implicit goal `true` of a spec without liveness lines says so).
    pub fn goal(&self, j: u32) -> String {
        self.goals
            .get(j as usize)
            .cloned()
            .unwrap_or_else(|| "no goal (the spec has no [SYS_LIVENESS])".into())
    }

    /// The name of assumption `i` as solved, or `None` when the spec has no
    /// `[ENV_LIVENESS]` (the implicit assumption `true` is nothing to name).
    pub fn assumption(&self, i: u32) -> Option<String> {
        self.assumptions.get(i as usize).cloned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_read_as_numbers_and_goals_by_line() {
        let text = "[INPUT]\ndoor_open\n[OUTPUT]\nroom: 1...3\n[SYS_LIVENESS]\nroom = 3\n";
        let spec = crate::spec::structured::parse(text, "t").unwrap();
        let r = Readable::new(&spec, Some(text));
        let n = spec.vocab.len();
        let mut state = vec![0u8; n];
        state[0] = 1;
        // room = 1 + 2 (bit 1 set).
        let bit1 = spec.ints[0].bits[1].index();
        state[bit1] = 1;
        assert_eq!(Readable::label(&r.values(&state)), "door_open room=3");
        assert_eq!(r.goal(0), "goal 1 `room = 3` (line 6)");
        assert_eq!(r.assumption(0), None);
        assert_eq!(Readable::label(&r.values(&state[..1])), "door_open");
        assert_eq!(Readable::label(&r.values(&vec![0; n])), "!door_open room=1");
    }
}
