//! Checking a system strategy: initial coverage, safety of every reachable edge, one
//! successor per allowed environment move, and no reachable cycle the system loses.

use super::common::{
    check_variables, first_false, pack, reachable, semantics_name, KeySet, Prepared,
};
use super::scc::Graph;
use super::{CheckError, CheckReport};
use crate::logic::enumerate::{Enumerator, Target};
use crate::solution::{InitSemantics, Strategy};
use crate::spec::Spec;

/// Checks that `s` is a winning strategy for the system in `spec` under `semantics`.
///
/// Verified, without any fixpoint computation:
/// * the variable names equal the spec's vocabulary, in order, and every node is well
///   formed (a 0/1 value per variable, successor indices in range);
/// * every initial node satisfies θe ∧ θs, and the initial nodes cover what the
///   semantics demands: every input valuation x with θe (Slugs), or every full
///   valuation with θe ∧ θs (robotics);
/// * from every node reachable from the initial nodes, every successor's inputs are
///   allowed by ρe, every successor satisfies ρs, and every input move x' allowed by ρe
///   has a successor carrying it;
/// * no reachable cycle satisfies every assumption on some edge while some guarantee
///   holds on none of its edges (checked per guarantee by SCCs of the graph without the
///   edges where that guarantee holds).
pub fn check_strategy(
    spec: &Spec,
    s: &Strategy,
    semantics: InitSemantics,
) -> Result<CheckReport, CheckError> {
    let mut p = Prepared::new(spec, semantics)?;
    check_variables(p.vocab(), &s.variables)?;
    let n = s.nodes.len();
    let w = p.words;
    let mut states = vec![0u64; n * w];
    for (i, node) in s.nodes.iter().enumerate() {
        if node.state.len() != p.n_vars {
            return Err(CheckError::MalformedNode {
                node: i,
                reason: format!(
                    "state has {} values, the spec has {} variables",
                    node.state.len(),
                    p.n_vars
                ),
            });
        }
        pack(&node.state, &mut states[i * w..(i + 1) * w]).map_err(|k| {
            CheckError::MalformedNode {
                node: i,
                reason: format!(
                    "value {} of variable {} is not 0 or 1",
                    node.state[k], s.variables[k]
                ),
            }
        })?;
        if let Some(t) = node.trans.iter().find(|t| **t as usize >= n) {
            return Err(CheckError::MalformedNode {
                node: i,
                reason: format!("successor {t} is out of range ({n} nodes)"),
            });
        }
    }
    let state = |i: usize| &states[i * w..(i + 1) * w];
    for &i in &s.initial {
        if i as usize >= n {
            return Err(CheckError::BadInitialIndex {
                index: i as usize,
                nodes: n,
            });
        }
    }

    // Initial nodes: validity, then coverage.
    for &i in &s.initial {
        let i = i as usize;
        let v = state(i);
        for (name, progs) in [("ENV_INIT", &p.env_init), ("SYS_INIT", &p.sys_init)] {
            if let Some(k) = first_false(progs, v, v, &mut p.scratch) {
                return Err(CheckError::InitialViolation {
                    node: i,
                    state: p.show(v),
                    condition: format!("{name} conjunct {k}"),
                });
            }
        }
    }
    let mut keys = KeySet::new(w);
    let mut buf = Vec::with_capacity(w);
    let zeros = vec![0u64; w];
    let init_enum = match semantics {
        InitSemantics::Slugs => {
            for &i in &s.initial {
                p.env_part(state(i as usize), &mut buf);
                keys.push(&buf);
            }
            let fs: Vec<_> = spec.env_init.iter().map(|l| l.formula).collect();
            Enumerator::new(
                &spec.arena,
                &fs,
                p.vocab().env_vars().collect(),
                Target::Current,
                w,
            )
        }
        InitSemantics::Robotics => {
            for &i in &s.initial {
                keys.push(state(i as usize));
            }
            let fs: Vec<_> = spec
                .env_init
                .iter()
                .chain(&spec.sys_init)
                .map(|l| l.formula)
                .collect();
            Enumerator::new(
                &spec.arena,
                &fs,
                p.vocab().iter().map(|(id, _)| id).collect(),
                Target::Current,
                w,
            )
        }
    };
    keys.finish();
    let mut missing: Option<Vec<u64>> = None;
    init_enum.for_each(&zeros, &zeros, &mut p.ws, &mut |v| {
        if keys.contains(v) {
            true
        } else {
            missing = Some(v.to_vec());
            false
        }
    });
    if let Some(v) = missing {
        return Err(CheckError::MissingInitial {
            state: match semantics {
                InitSemantics::Slugs => p.show_env(&v),
                InitSemantics::Robotics => p.show(&v),
            },
            semantics: semantics_name(semantics),
        });
    }

    let reached = reachable(n, &s.initial, |u| &s.nodes[u].trans);

    // Edges: safety, env-move coverage, liveness labels.
    let na = p.assumptions.len();
    let ng = p.guarantees.len();
    let mut graph = Graph::new(na + ng);
    let mut report = CheckReport {
        nodes: n,
        initial_nodes: s.initial.len(),
        ..CheckReport::default()
    };
    for (u, &is_reached) in reached.iter().enumerate() {
        if !is_reached {
            graph.end_node();
            continue;
        }
        report.reachable_nodes += 1;
        let v = state(u);
        keys.clear();
        for &t in &s.nodes[u].trans {
            let t = t as usize;
            let vt = state(t);
            if let Some(k) = p.env_violation(v, vt) {
                return Err(CheckError::EnvSafetyViolation {
                    node: u,
                    succ: Some(t),
                    state: p.show(v),
                    env_move: p.show_env(vt),
                    conjunct: k,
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
            p.env_part(vt, &mut buf);
            keys.push(&buf);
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
        keys.finish();
        let mut missing: Option<Vec<u64>> = None;
        let mut moves = 0usize;
        p.env_moves.for_each(v, &zeros, &mut p.trans_ws, &mut |x| {
            moves += 1;
            if keys.contains(x) {
                true
            } else {
                missing = Some(x.to_vec());
                false
            }
        });
        if let Some(x) = missing {
            return Err(CheckError::MissingEnvMove {
                node: u,
                state: p.show(v),
                env_move: p.show_env(&x),
            });
        }
        report.env_moves += moves;
        if moves == 0 {
            report.env_deadlocks += 1;
        }
    }
    report.edges = graph.edges();

    // Cycles: for each guarantee, none of the SCCs avoiding it may meet every assumption.
    let required: Vec<usize> = (0..na).collect();
    for j in 0..ng {
        report.scc_passes += 1;
        let keep = |e: usize| !graph.label(e, na + j);
        if let Some(u) = graph.find_component(&keep, &required) {
            return Err(CheckError::LosingCycle {
                node: u,
                state: p.show(state(u)),
                guarantee: j,
            });
        }
    }
    Ok(report)
}
