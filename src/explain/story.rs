//! The counter-strategy told as one play: from an initial state, the environment's
//! moves and the system's replies, up to a dead end (with the system lines that leave
//! no reply there) or a cycle that avoids a goal.

use super::lines::{Candidate, Kind};
use crate::game::extract::counter_play;
use crate::game::{self, fixpoint, CounterStrategy, GameError, SolveOptions};
use crate::logic::enumerate::{Enumerator, Target};
use crate::logic::{NodeId, Program, VarId};
use crate::spec::readable::{Readable, Value};
use crate::spec::Spec;

/// The most steps a story tells before its ending; a longer play is cut and says so.
pub const MAX_STEPS: usize = 20;

/// One state of the play.
#[derive(Clone, Debug)]
pub struct Step {
    /// The environment's values.
    pub env: Vec<Value>,
    /// The system's values.
    pub sys: Vec<Value>,
    /// The task's predicates that hold (its own words for the state), if it has any.
    pub words: Vec<String>,
}

/// How the play ends.
#[derive(Clone, Debug)]
pub enum Ending {
    /// The environment moved to `env` and the system has no legal reply; `blocking`
    /// is a minimal set of the spec's candidate lines that, with the others that are
    /// not candidates (e.g. the skill encoding), leave no reply. With `initial`, there
    /// is no initial system value for the environment's first values.
    DeadEnd {
        /// The environment's values the system cannot answer.
        env: Vec<Value>,
        /// The task's predicates that hold there.
        words: Vec<String>,
        /// Whether this is the start (no initial value allowed).
        initial: bool,
        /// The lines that block every reply.
        blocking: Vec<Candidate>,
    },
    /// The play returns to step `back_to` for ever while goal `goal` never holds.
    Cycle {
        /// The step the last one moves back to.
        back_to: usize,
        /// The guarantee (index as solved) the environment blocks.
        goal: u32,
    },
    /// The play is longer than [`MAX_STEPS`]; the rest is not told.
    Cut,
}

/// The play, its ending and the names to tell it with.
#[derive(Clone, Debug)]
pub struct Story {
    /// The states, the first initial.
    pub steps: Vec<Step>,
    /// How it ends.
    pub ending: Ending,
}

/// Tells one play of the counter-strategy of `spec` (which must be unrealizable);
/// `candidates` are the spec's lines that may be named as blocking at a dead end,
/// `words` named formulas over the current state (the task's predicates) that say
/// where the play is.
pub fn tell(
    spec: &Spec,
    candidates: &[Candidate],
    readable: &Readable,
    words: &[(String, NodeId)],
    opts: &SolveOptions,
) -> Result<Option<Story>, GameError> {
    let g = game::graph::explore_until(spec, opts.max_states, opts.max_graph_bytes, opts.deadline)?;
    let win = fixpoint::winning_until(&g, opts.deadline).map_err(|d| GameError::TimeLimit {
        phase: "solving the game",
        states: g.n_states(),
        edges: g.n_choices() + g.n_edges(),
        limit: d.limit,
    })?;
    let Some((start, dead)) = game::losing_start(&g, &win.z, opts.semantics) else {
        return Ok(None);
    };
    let names: Vec<String> = spec.vocab.iter().map(|(_, v)| v.name.clone()).collect();
    let play = counter_play(&g, &win, &names, &start, dead);
    Ok(Some(tell_counter(
        spec,
        candidates,
        readable,
        words,
        &play.strategy,
    )))
}

/// [`tell`] from a counter-strategy already built (e.g. by the BDD backend, where the
/// explicit game does not fit), in the explicit [`CounterStrategy`] shape.
pub fn tell_counter(
    spec: &Spec,
    candidates: &[Candidate],
    readable: &Readable,
    words: &[(String, NodeId)],
    cs: &CounterStrategy,
) -> Story {
    let walk = walk(cs);
    story_of(spec, candidates, readable, words, cs, &walk)
}

/// The nodes of one play in which the system does its best. Where the environment
/// forces a dead end, the system delays it as long as it can (each reply the one
/// farthest from a forced dead end). Where the system can avoid dead ends for ever, the
/// play is the shortest lasso over such nodes in which the system acts at least once
/// (its values change): a play where it only waits would not show why trying fails.
fn walk(cs: &CounterStrategy) -> Walk {
    let Some(&first) = cs.initial.first() else {
        return Walk {
            path: Vec::new(),
            back_to: None,
        };
    };
    let forced = dead_end_distance(cs);
    if forced[first as usize].is_some() {
        return delay_dead_end(cs, first, &forced);
    }
    let free = |t: u32| forced[t as usize].is_none();
    let acts = |from: u32, to: u32| {
        let sys = |n: u32| &cs.nodes[n as usize].state[cs.n_env..];
        sys(from) != sys(to)
    };
    // Shortest path to a node reached after the system acted, over (node, acted).
    let n = cs.nodes.len();
    let mut parent: Vec<Option<(u32, bool)>> = vec![None; 2 * n];
    let key = |node: u32, acted: bool| node as usize * 2 + usize::from(acted);
    parent[key(first, false)] = Some((first, false));
    let mut queue = std::collections::VecDeque::from([(first, false)]);
    let mut end = None;
    while let Some((node, acted)) = queue.pop_front() {
        if acted {
            end = Some(node);
            break;
        }
        for &t in cs.nodes[node as usize].trans.iter().filter(|&&t| free(t)) {
            let a = acts(node, t);
            if parent[key(t, a)].is_none() {
                parent[key(t, a)] = Some((node, acted));
                queue.push_back((t, a));
            }
        }
    }
    let Some(end) = end else {
        return shortest_lasso(cs, vec![first], &free);
    };
    let mut path = vec![end];
    let (mut at, mut acted) = (end, true);
    while (at, acted) != (first, false) {
        let Some(p) = parent[key(at, acted)] else {
            break;
        };
        (at, acted) = p;
        path.push(at);
    }
    path.reverse();
    // Nodes may repeat on the way (waiting, then acting): cut at the first repeat.
    let mut seen = vec![false; n];
    let mut simple = Vec::new();
    for p in path {
        if seen[p as usize] {
            let back_to = simple.iter().position(|&q| q == p);
            return Walk {
                path: simple,
                back_to,
            };
        }
        seen[p as usize] = true;
        simple.push(p);
    }
    shortest_lasso(cs, simple, &free)
}

/// `path` continued by the shortest way from its last node back to any of its nodes
/// over nodes `free` allows (or, if none leads back, the first free successors until
/// a node repeats).
fn shortest_lasso(cs: &CounterStrategy, path: Vec<u32>, free: &dyn Fn(u32) -> bool) -> Walk {
    let n = cs.nodes.len();
    let Some(&last) = path.last() else {
        return Walk {
            path,
            back_to: None,
        };
    };
    let on_path: Vec<Option<usize>> = {
        // Where each node sits on the path.
        let mut v = vec![None; n];
        for (i, &p) in path.iter().enumerate() {
            v[p as usize] = Some(i);
        }
        v
    };
    let mut parent = vec![u32::MAX; n];
    let mut queue = std::collections::VecDeque::from([last]);
    while let Some(node) = queue.pop_front() {
        for &t in cs.nodes[node as usize].trans.iter().filter(|&&t| free(t)) {
            if let Some(back_to) = on_path[t as usize] {
                let mut tail = vec![];
                let mut at = node;
                while at != last {
                    tail.push(at);
                    at = parent[at as usize];
                }
                tail.reverse();
                let mut path = path;
                path.extend(tail);
                return Walk {
                    path,
                    back_to: Some(back_to),
                };
            }
            if parent[t as usize] == u32::MAX {
                parent[t as usize] = node;
                queue.push_back(t);
            }
        }
    }
    // No way back: on to a cycle elsewhere, which a finite graph must close.
    let mut path = path;
    let mut seen = on_path;
    loop {
        let at = *path.last().unwrap_or(&last);
        let Some(&t) = cs.nodes[at as usize].trans.iter().find(|&&t| free(t)) else {
            return Walk {
                path,
                back_to: None,
            };
        };
        if let Some(back_to) = seen[t as usize] {
            return Walk {
                path,
                back_to: Some(back_to),
            };
        }
        seen[t as usize] = Some(path.len());
        path.push(t);
    }
}

/// The play from `first` in which every system reply is the one farthest from a
/// forced dead end, up to the dead end.
fn delay_dead_end(cs: &CounterStrategy, first: u32, forced: &[Option<u32>]) -> Walk {
    let mut path = vec![first];
    loop {
        let at = *path.last().unwrap_or(&first) as usize;
        let Some(&t) = cs.nodes[at]
            .trans
            .iter()
            .max_by_key(|&&t| (forced[t as usize].unwrap_or(u32::MAX), std::cmp::Reverse(t)))
        else {
            return Walk {
                path,
                back_to: None,
            };
        };
        path.push(t);
        if cs.nodes[t as usize].dead_end || path.len() > MAX_STEPS {
            return Walk {
                path,
                back_to: None,
            };
        }
    }
}

/// The nodes of a play, and the index in `path` the last node moves back to.
struct Walk {
    path: Vec<u32>,
    back_to: Option<usize>,
}

/// Per node of the counter-strategy: in how many steps the environment forces a dead
/// end whatever the system replies (`None`: the system can avoid dead ends for ever).
fn dead_end_distance(cs: &CounterStrategy) -> Vec<Option<u32>> {
    let n = cs.nodes.len();
    let mut dist: Vec<Option<u32>> = cs
        .nodes
        .iter()
        .map(|node| node.dead_end.then_some(0))
        .collect();
    // Backward attractor by rounds: a node is forced at d + 1 once every successor is
    // forced within d. Rounds stop when none joins.
    let mut round = 0;
    loop {
        let mut joined = Vec::new();
        for i in 0..n {
            let node = &cs.nodes[i];
            if dist[i].is_some() || node.trans.is_empty() {
                continue;
            }
            if node
                .trans
                .iter()
                .all(|&t| dist[t as usize].is_some_and(|d| d <= round))
            {
                joined.push(i);
            }
        }
        if joined.is_empty() {
            return dist;
        }
        for i in joined {
            dist[i] = Some(round + 1);
        }
        round += 1;
    }
}

fn story_of(
    spec: &Spec,
    candidates: &[Candidate],
    readable: &Readable,
    words: &[(String, NodeId)],
    cs: &CounterStrategy,
    walk: &Walk,
) -> Story {
    let n_words = spec.vocab.words();
    let path = &walk.path;
    let live: Vec<u32> = path
        .iter()
        .copied()
        .filter(|&n| !cs.nodes[n as usize].dead_end)
        .collect();
    let said: Vec<(String, Program)> = words
        .iter()
        .map(|(n, f)| (n.clone(), Program::compile(&spec.arena, *f)))
        .collect();
    let in_words = |bits: &[u8]| -> Vec<String> {
        let packed = pack(n_words, bits);
        let mut scratch = Vec::new();
        said.iter()
            .filter(|(_, p)| p.eval(&packed, &packed, &mut scratch))
            .map(|(n, _)| n.clone())
            .collect()
    };
    // Nodes that differ only in the counter-strategy's memory read the same: one step.
    let mut steps: Vec<Step> = Vec::new();
    let mut step_of: Vec<usize> = Vec::new();
    for &n in &live {
        let state = &cs.nodes[n as usize].state;
        let step = Step {
            env: readable.player_values(state, true),
            sys: readable.player_values(state, false),
            words: in_words(state),
        };
        if steps
            .last()
            .is_none_or(|l: &Step| l.env != step.env || l.sys != step.sys)
        {
            steps.push(step);
        }
        step_of.push(steps.len() - 1);
    }
    let ending = match path.last() {
        Some(&n) if cs.nodes[n as usize].dead_end => {
            let node = &cs.nodes[n as usize];
            let initial = live.is_empty();
            let blocking = match live.last() {
                Some(&prev) => {
                    let p = &cs.nodes[prev as usize];
                    let cur = pack(n_words, &p.state);
                    let next = pack(n_words, p.env_move.as_deref().unwrap_or(&[]));
                    blocking_lines(spec, candidates, false, &cur, &next)
                }
                None => blocking_lines(spec, candidates, true, &pack(n_words, &node.state), &[]),
            };
            Ending::DeadEnd {
                env: readable.values(&node.state),
                words: in_words(&node.state),
                initial,
                blocking,
            }
        }
        Some(&n) => match walk.back_to {
            Some(back_to) => Ending::Cycle {
                back_to: step_of.get(back_to).copied().unwrap_or(0),
                goal: cs.nodes[n as usize].guarantee,
            },
            None => Ending::Cut,
        },
        None => Ending::Cut,
    };
    if steps.len() > MAX_STEPS {
        steps.truncate(MAX_STEPS);
        return Story {
            steps,
            ending: Ending::Cut,
        };
    }
    Story { steps, ending }
}

/// A valuation `bits` (0/1 per variable, environment first; missing ones false) packed
/// as a state of `n_words` words.
fn pack(n_words: usize, bits: &[u8]) -> Vec<u64> {
    let mut words = vec![0u64; n_words];
    for (i, &b) in bits.iter().enumerate() {
        if b == 1 {
            words[i / 64] |= 1 << (i % 64);
        }
    }
    words
}

/// A minimal set of candidate lines (initial lines at the start, safety lines
/// otherwise) that, with every non-candidate line of the same kind, leaves the system
/// no value: for a reply, after current state `cur` and environment move `next`; at
/// the start, for environment values `cur`.
fn blocking_lines(
    spec: &Spec,
    candidates: &[Candidate],
    initial: bool,
    cur: &[u64],
    next: &[u64],
) -> Vec<Candidate> {
    let kind = if initial { Kind::Init } else { Kind::Safety };
    let named: Vec<&Candidate> = candidates.iter().filter(|c| c.kind() == kind).collect();
    let is_named = |f: NodeId| named.iter().any(|c| c.line(spec).formula == f);
    let all: Vec<NodeId> = if initial {
        spec.formulas(crate::spec::Section::SysInit)
    } else {
        spec.sys_safety()
    };
    let fixed: Vec<NodeId> = all.iter().copied().filter(|&f| !is_named(f)).collect();
    let sys_vars: Vec<VarId> = spec.vocab.sys_vars().collect();
    let words = spec.vocab.words();
    let has_value = |lines: &[NodeId]| -> bool {
        let target = if initial {
            Target::Current
        } else {
            Target::Next
        };
        let e = Enumerator::new(&spec.arena, lines, sys_vars.clone(), target, words);
        let mut found = false;
        let mut ws = crate::logic::enumerate::Workspace::default();
        let (fixed_copy, base) = if initial { (cur, cur) } else { (cur, next) };
        e.for_each(fixed_copy, base, &mut ws, &mut |_| {
            found = true;
            false
        });
        found
    };
    // Deletion: drop every named line without which there is still no value.
    let mut kept: Vec<&Candidate> = named.clone();
    let mut i = 0;
    while i < kept.len() {
        let mut lines = fixed.clone();
        lines.extend(
            kept.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, c)| c.line(spec).formula),
        );
        if has_value(&lines) {
            i += 1;
        } else {
            kept.remove(i);
        }
    }
    kept.into_iter().copied().collect()
}
