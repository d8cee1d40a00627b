//! Checking an environment counter-strategy: its initial nodes witness the failure of
//! the initial condition, every reachable move is legal and answered by every legal
//! system reply, dead ends are real, and no reachable cycle is won by the system.

use super::common::{
    check_variables, first_false, pack, reachable, semantics_name, KeySet, Prepared,
};
use super::scc::Graph;
use super::{CheckError, CheckReport};
use crate::logic::enumerate::{Enumerator, Target};
use crate::solution::{CounterStrategy, InitSemantics};
use crate::spec::Spec;

/// Checks that `c` is a winning strategy for the environment in `spec` under
/// `semantics`, i.e. a witness of unrealizability.
///
/// Verified, without any fixpoint computation:
/// * the variable names equal the spec's vocabulary, `n_env` its number of inputs, and
///   every node is well formed (full states in ordinary nodes, inputs only in dead ends,
///   an input vector as `env_move`, successor indices in range);
/// * the initial nodes satisfy θe ∧ θs and witness the failure of the initial condition:
///   under Slugs semantics some input valuation x with θe has all its θs-completions
///   (x, y) among the initial nodes, or has none and is given as an initial dead end;
///   under robotics semantics there is at least one initial node;
/// * every reachable ordinary node has an `env_move` allowed by ρe; if the system has
///   legal replies to it, the successors are exactly ordinary nodes (x', y') with ρs, one
///   at least for every legal y'; if it has none, the only successor is a dead end
///   holding x';
/// * no reachable cycle is won by the system: none avoids an assumption on all its edges
///   and none has every guarantee on some edge (SCC checks).
pub fn check_counter_strategy(
    spec: &Spec,
    c: &CounterStrategy,
    semantics: InitSemantics,
) -> Result<CheckReport, CheckError> {
    let mut p = Prepared::new(spec, semantics)?;
    check_variables(p.vocab(), &c.variables)?;
    if c.n_env != p.n_env {
        return Err(CheckError::EnvCountMismatch {
            expected: p.n_env,
            found: c.n_env,
        });
    }
    let n = c.nodes.len();
    let w = p.words;
    let mut states = vec![0u64; n * w];
    let mut moves = vec![0u64; n * w];
    for (i, node) in c.nodes.iter().enumerate() {
        let bad = |reason: String| CheckError::MalformedNode { node: i, reason };
        let expected = if node.dead_end { p.n_env } else { p.n_vars };
        if node.state.len() != expected {
            return Err(bad(format!(
                "state has {} values, expected {expected} ({})",
                node.state.len(),
                if node.dead_end {
                    "a dead end holds the environment variables only"
                } else {
                    "all variables"
                }
            )));
        }
        pack(&node.state, &mut states[i * w..(i + 1) * w]).map_err(|k| {
            bad(format!(
                "value {} of variable {} is not 0 or 1",
                node.state[k], c.variables[k]
            ))
        })?;
        if let Some(t) = node.trans.iter().find(|t| **t as usize >= n) {
            return Err(bad(format!("successor {t} is out of range ({n} nodes)")));
        }
        if node.dead_end {
            if node.env_move.is_some() || !node.trans.is_empty() {
                return Err(bad(
                    "a dead end has neither an environment move nor successors".to_string(),
                ));
            }
        } else if let Some(m) = &node.env_move {
            if m.len() != p.n_env {
                return Err(bad(format!(
                    "env_move has {} values, the spec has {} environment variables",
                    m.len(),
                    p.n_env
                )));
            }
            pack(m, &mut moves[i * w..(i + 1) * w]).map_err(|k| {
                bad(format!(
                    "env_move value {} of variable {} is not 0 or 1",
                    m[k], c.variables[k]
                ))
            })?;
        }
    }
    let state = |i: usize| &states[i * w..(i + 1) * w];
    let dead = |i: usize| c.nodes[i].dead_end;
    for &i in &c.initial {
        if i as usize >= n {
            return Err(CheckError::BadInitialIndex {
                index: i as usize,
                nodes: n,
            });
        }
    }
    let zeros = vec![0u64; w];
    let sys_init_fs: Vec<_> = spec.sys_init.iter().map(|l| l.formula).collect();
    let sys_init_enum = Enumerator::new(
        &spec.arena,
        &sys_init_fs,
        p.vocab().sys_vars().collect(),
        Target::Current,
        w,
    );

    // Initial nodes: each must be a legal start; together they must witness failure.
    let sem = semantics_name(semantics);
    let mut witnessed = false;
    for &i in &c.initial {
        let i = i as usize;
        let v = state(i);
        if dead(i) && semantics == InitSemantics::Robotics {
            return Err(CheckError::NoInitialWitness {
                semantics: sem,
                reason: format!(
                    "initial node {i} is a dead end, but under robotics semantics initial states are full valuations with θe ∧ θs"
                ),
            });
        }
        if let Some(k) = first_false(&p.env_init, v, v, &mut p.scratch) {
            return Err(CheckError::InitialViolation {
                node: i,
                state: if dead(i) { p.show_env(v) } else { p.show(v) },
                condition: format!("ENV_INIT conjunct {k}"),
            });
        }
        if dead(i) {
            let mut reply: Option<Vec<u64>> = None;
            sys_init_enum.for_each(&zeros, v, &mut p.ws, &mut |y| {
                reply = Some(y.to_vec());
                false
            });
            if let Some(y) = reply {
                return Err(CheckError::NoInitialWitness {
                    semantics: sem,
                    reason: format!(
                        "initial node {i} is a dead end for inputs {}, but SYS_INIT allows {}",
                        p.show_env(v),
                        p.show_sys(&y)
                    ),
                });
            }
            witnessed = true;
        } else if let Some(k) = first_false(&p.sys_init, v, v, &mut p.scratch) {
            return Err(CheckError::InitialViolation {
                node: i,
                state: p.show(v),
                condition: format!("SYS_INIT conjunct {k}"),
            });
        } else if semantics == InitSemantics::Robotics {
            witnessed = true;
        }
    }
    if semantics == InitSemantics::Slugs && !witnessed {
        // Some input valuation of an initial node must have all its θs-completions initial.
        let mut keys = KeySet::new(w);
        for &i in &c.initial {
            keys.push(state(i as usize));
        }
        keys.finish();
        let mut first_gap: Option<(Vec<u64>, Vec<u64>)> = None;
        let mut buf = Vec::with_capacity(w);
        let mut tried: hashbrown::HashSet<Vec<u64>> = hashbrown::HashSet::new();
        for &i in &c.initial {
            p.env_part(state(i as usize), &mut buf);
            if !tried.insert(buf.clone()) {
                continue;
            }
            let mut gap: Option<Vec<u64>> = None;
            sys_init_enum.for_each(&zeros, &buf, &mut p.ws, &mut |y| {
                if keys.contains(y) {
                    true
                } else {
                    gap = Some(y.to_vec());
                    false
                }
            });
            match gap {
                None => {
                    witnessed = true;
                    break;
                }
                Some(y) => {
                    if first_gap.is_none() {
                        first_gap = Some((buf.clone(), y));
                    }
                }
            }
        }
        if !witnessed {
            return Err(CheckError::NoInitialWitness {
                semantics: sem,
                reason: match first_gap {
                    Some((_, y)) => format!(
                        "the system may start in {}, which is not an initial node (and no other input valuation is fully covered)",
                        p.show(&y)
                    ),
                    None => "there are no initial nodes".to_string(),
                },
            });
        }
    }
    if semantics == InitSemantics::Robotics && !witnessed {
        return Err(CheckError::NoInitialWitness {
            semantics: sem,
            reason: "there are no initial nodes".to_string(),
        });
    }

    let reached = reachable(n, &c.initial, |u| &c.nodes[u].trans);

    // Moves, replies, dead ends and liveness labels.
    let na = p.assumptions.len();
    let ng = p.guarantees.len();
    let mut graph = Graph::new(na + ng);
    let mut report = CheckReport {
        nodes: n,
        initial_nodes: c.initial.len(),
        ..CheckReport::default()
    };
    let mut keys = KeySet::new(w);
    let mut buf = Vec::with_capacity(w);
    for (u, &is_reached) in reached.iter().enumerate() {
        if !is_reached {
            graph.end_node();
            continue;
        }
        report.reachable_nodes += 1;
        if dead(u) {
            report.dead_ends += 1;
            graph.end_node();
            continue;
        }
        let v = state(u);
        if c.nodes[u].env_move.is_none() {
            return Err(CheckError::EnvMoveAbsent {
                node: u,
                state: p.show(v),
            });
        }
        let x = &moves[u * w..(u + 1) * w];
        report.env_moves += 1;
        if let Some(k) = p.env_violation(v, x) {
            return Err(CheckError::EnvSafetyViolation {
                node: u,
                succ: None,
                state: p.show(v),
                env_move: p.show_env(x),
                conjunct: k,
            });
        }
        let trans = &c.nodes[u].trans;
        keys.clear();
        for &t in trans {
            if !dead(t as usize) {
                keys.push(state(t as usize));
            }
        }
        keys.finish();
        let mut replies = 0usize;
        let mut missing: Option<Vec<u64>> = None;
        p.sys_replies.for_each(v, x, &mut p.trans_ws, &mut |y| {
            replies += 1;
            if keys.contains(y) {
                true
            } else {
                missing = Some(y.to_vec());
                false
            }
        });
        if replies == 0 {
            // The system is stuck after this move: the only successor is a dead end at x'.
            let ok = trans.len() == 1 && dead(trans[0] as usize) && state(trans[0] as usize) == x;
            if !ok {
                return Err(CheckError::BadDeadEnd {
                    node: u,
                    state: p.show(v),
                    reason: format!(
                        "the system has no legal reply to the move {}, so the successors must be exactly one dead end holding it (found {:?})",
                        p.show_env(x),
                        trans
                    ),
                });
            }
            graph.end_node();
            continue;
        }
        for &t in trans {
            let t = t as usize;
            let vt = state(t);
            if dead(t) {
                return Err(CheckError::BadDeadEnd {
                    node: u,
                    state: p.show(v),
                    reason: format!(
                        "successor {t} is a dead end, but the system has legal replies to the move {}",
                        p.show_env(x)
                    ),
                });
            }
            p.env_part(vt, &mut buf);
            if buf[..] != *x {
                return Err(CheckError::WrongSuccessorEnv {
                    node: u,
                    state: p.show(v),
                    succ: t,
                    expected: p.show_env(x),
                    found: p.show_env(vt),
                });
            }
            if let Some(k) = p.sys_violation(v, vt) {
                return Err(CheckError::SysSafetyViolation {
                    node: u,
                    succ: t,
                    state: p.show(v),
                    next: p.show(vt),
                    conjunct: k,
                });
            }
            let e = graph.push_edge(t as u32);
            for (k, prog) in p.assumptions.iter().enumerate() {
                if prog.eval(v, vt, &mut p.scratch) {
                    graph.set_label(e, k);
                }
            }
            for (k, prog) in p.guarantees.iter().enumerate() {
                if prog.eval(v, vt, &mut p.scratch) {
                    graph.set_label(e, na + k);
                }
            }
        }
        graph.end_node();
        if let Some(y) = missing {
            return Err(CheckError::MissingSysReply {
                node: u,
                state: p.show(v),
                env_move: p.show_env(x),
                reply: p.show_sys(&y),
            });
        }
        report.sys_replies += replies;
    }
    report.edges = graph.edges();

    // Cycles the system would win: (a) one avoiding an assumption, (b) one meeting every
    // guarantee.
    for i in 0..na {
        report.scc_passes += 1;
        let keep = |e: usize| !graph.label(e, i);
        if let Some(u) = graph.find_component(&keep, &[]) {
            return Err(CheckError::SystemWinningCycle {
                node: u,
                state: p.show(state(u)),
                reason: format!("assumption {i} holds on none of its edges"),
            });
        }
    }
    report.scc_passes += 1;
    let all: Vec<usize> = (na..na + ng).collect();
    if let Some(u) = graph.find_component(&|_| true, &all) {
        return Err(CheckError::SystemWinningCycle {
            node: u,
            state: p.show(state(u)),
            reason: "every guarantee holds on some of its edges".to_string(),
        });
    }
    Ok(report)
}
