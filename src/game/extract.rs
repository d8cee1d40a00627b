//! Strategy and counter-strategy extraction from the fixpoint.
//!
//! Strategy (memory = current guarantee j): in a choice node pick the first ring r and
//! assumption i, in the fixpoint's order, for which some reply is in
//! `T(j,r,i) = (Js_j ∧ Z') ∨ Y_r' ∨ (¬Je_i ∧ X_{r,i}')`, and a reply in it, preferring
//! one that reaches the goal. This per-choice rank never increases along a play, which
//! makes the strategy winning (as in Slugs). When the reply fulfils guarantee j and lands
//! in Z the memory moves on, past every further guarantee the same reply fulfils.
//!
//! Counter-strategy (memory = outer iteration k, blocked guarantee j, assumption i
//! pursued): a losing state left Z in iteration k because `Y_j(Z_k)` misses it. Outside
//! `Y_j(Z_k)` the environment can keep every reply outside `Y_j(Z_k)`, never let goal j
//! lead back into `Z_k`, and attract the play to an edge fulfilling assumption i; a
//! reply that does fulfil goal j leads outside `Z_k`, to a state removed earlier, whose
//! own memory takes over.

use super::bitset::BitSet;
use super::counters::{ClassMap, SetCounters};
use super::fixpoint::{mu_y, Ring, Winning};
use super::graph::{Graph, Label};
use super::strategy::{CounterNode, CounterStrategy, Strategy, StrategyNode};
use crate::logic::get_bit;
use hashbrown::HashMap;

fn bits(words: &[u64], n: usize) -> Vec<u8> {
    (0..n).map(|i| get_bit(words, i) as u8).collect()
}

/// Builds the system strategy from the initial states in `win.z`.
pub fn strategy(g: &Graph, win: &Winning, names: &[String]) -> Strategy {
    strategy_avoiding(g, win, names, None)
}

/// [`strategy`] that, among the replies of the same rank, prefers one whose target is
/// not in `avoid` (for repair: replies that start no new skill, so that the strategy
/// starts new skills only where it has to do so at that rank). Any reply of the rank
/// wins, so the strategy is as winning as [`strategy`]'s.
pub fn strategy_avoiding(
    g: &Graph,
    win: &Winning,
    names: &[String],
    avoid: Option<&BitSet>,
) -> Strategy {
    let m = machine(g, win, avoid);
    let nodes = m
        .nodes
        .iter()
        .zip(m.trans)
        .map(|(&(s, j), trans)| StrategyNode {
            rank: j,
            state: bits(g.states.get(s), g.n_vars),
            trans,
        })
        .collect();
    Strategy {
        variables: names.to_vec(),
        nodes,
        initial: m.initial,
    }
}

/// A strategy over the graph's own ids: per node its state and goal (memory), and its
/// successors, one per environment move.
#[derive(Clone, Debug, Default)]
pub struct Machine {
    /// (state, goal) per node.
    pub nodes: Vec<(u32, u32)>,
    /// Successor nodes per node.
    pub trans: Vec<Vec<u32>>,
    /// The initial nodes.
    pub initial: Vec<u32>,
}

/// The strategy of [`strategy_avoiding`] as a [`Machine`].
pub fn machine(g: &Graph, win: &Winning, avoid: Option<&BitSet>) -> Machine {
    let goals = g.guarantees.len();
    let rings: Vec<Vec<Ring>> = (0..goals).map(|j| mu_y(g, &win.z, j, true).1).collect();
    let z = &win.z;
    let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
    let mut m = Machine::default();
    let mut node_of = |s: u32, j: u32, m: &mut Machine| {
        *ids.entry((s, j)).or_insert_with(|| {
            m.nodes.push((s, j));
            m.trans.push(Vec::new());
            (m.nodes.len() - 1) as u32
        })
    };
    for grp in &g.init {
        for &s in &grp.states {
            if z.contains(s as usize) {
                let id = node_of(s, 0, &mut m);
                if !m.initial.contains(&id) {
                    m.initial.push(id);
                }
            }
        }
    }
    let mut head = 0;
    while head < m.nodes.len() {
        let (s, j) = m.nodes[head];
        let me = head;
        head += 1;
        let js = &g.guarantees[j as usize];
        let mut trans = Vec::new();
        for c in g.choices(s) {
            let Some(e) = pick_reply(g, z, js, &rings[j as usize], c, avoid) else {
                // Unreachable when s is winning for goal j; leave the move out so that
                // the checker reports it rather than hiding it.
                continue;
            };
            let t = g.entry_target[e as usize];
            let mut k = j;
            let mut turns = 0;
            // Only a reply into Z may move the memory on: a reply taken from a ring of
            // goal j can fulfil goal j while landing in Y_j \ Z, where only goal j's
            // rings (not the next goal's) say how to go on.
            let into_z = z.contains(t as usize);
            while into_z && turns < goals && g.guarantees[k as usize].holds(c, e) {
                k = (k + 1) % goals as u32;
                turns += 1;
            }
            let id = node_of(t, k, &mut m);
            trans.push(id);
        }
        m.trans[me] = trans;
    }
    m
}

/// The reply (an entry of `c`'s reply set) the strategy takes in choice node `c` for
/// the current goal, or `None` when `c`'s state is not winning for it; of the replies
/// of the first rank that has one, the first whose target is outside `avoid`, else
/// the first.
fn pick_reply(
    g: &Graph,
    z: &BitSet,
    js: &Label,
    rings: &[Ring],
    c: u32,
    avoid: Option<&BitSet>,
) -> Option<u32> {
    let target = |e: u32| g.entry_target[e as usize] as usize;
    let first = |ok: &dyn Fn(u32) -> bool| -> Option<u32> {
        let preferred = avoid.and_then(|a| g.edges(c).find(|&e| ok(e) && !a.contains(target(e))));
        preferred.or_else(|| g.edges(c).find(|&e| ok(e)))
    };
    // A reply fulfilling the goal into Z is in every T(j, r, i): take it first.
    if let Some(e) = first(&|e| js.holds(c, e) && z.contains(target(e))) {
        return Some(e);
    }
    for ring in rings {
        if let Some(e) = first(&|e| ring.y.contains(target(e))) {
            return Some(e);
        }
        for (je, x) in g.assumptions.iter().zip(&ring.x) {
            if let Some(e) = first(&|e| !je.holds(c, e) && x.contains(target(e))) {
                return Some(e);
            }
        }
    }
    None
}

/// The environment's game for one (outer iteration k, blocked guarantee j): the states
/// outside `Y_j(Z_k)` and, per assumption, the move that attracts towards it.
struct EnvGame {
    /// Per assumption: for each state, the choice node to take (u32::MAX: none).
    attract: Vec<Vec<u32>>,
}

fn env_game(g: &Graph, win: &Winning, k: usize, j: usize) -> EnvGame {
    let zk = &win.history[k];
    let (y, _) = mu_y(g, zk, j, false);
    let js = &g.guarantees[j];
    let n = g.n_states();
    // A reply is safe for the environment when it stays outside Y and, if it fulfils
    // goal j, leaves Z_k. Class bit 0: Js_j at the choice node, bit 1: Je_i.
    let safe = |cl: u8, e: u32| {
        let t = g.entry_target[e as usize] as usize;
        !y.contains(t) && (!js.in_class(cl & 1 != 0, e) || !zk.contains(t))
    };
    let mut attract = Vec::new();
    for je in &g.assumptions {
        let classes = ClassMap::new(g, |c| js.class_bit(c) as u8 | (je.class_bit(c) as u8) << 1);
        let fair = |cl: u8, e: u32| je.in_class(cl & 2 != 0, e);
        // A choice node is usable when all its replies are safe; it attracts once every
        // safe reply that does not fulfil assumption i leads into the attractor.
        let mut unsafe_replies = SetCounters::new(g, &classes, |cl, e| !safe(cl, e));
        let mut pending = SetCounters::new(g, &classes, |cl, e| safe(cl, e) && !fair(cl, e));
        let usable: Vec<bool> = (0..g.n_choices() as u32)
            .map(|c| unsafe_replies.is_zero(g, c))
            .collect();
        let usable = |c: u32| usable[c as usize];
        let mut choice_of = vec![u32::MAX; n];
        let mut queue = Vec::new();
        for c in 0..g.n_choices() as u32 {
            if usable(c) && pending.is_zero(g, c) {
                let s = g.choice_state[c as usize] as usize;
                if choice_of[s] == u32::MAX {
                    choice_of[s] = c;
                    queue.push(s as u32);
                }
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head];
            head += 1;
            for &e in g.incoming(t) {
                pending.lose(
                    g,
                    e,
                    |cl, e| safe(cl, e) && !fair(cl, e),
                    |c| {
                        let s = g.choice_state[c as usize] as usize;
                        if usable(c) && choice_of[s] == u32::MAX {
                            choice_of[s] = c;
                            queue.push(s as u32);
                        }
                    },
                );
            }
        }
        attract.push(choice_of);
    }
    EnvGame { attract }
}

/// Memory of a counter-strategy node.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum CKey {
    Live { s: u32, k: u32, j: u32, i: u32 },
    Dead { c: u32 },
    DeadInit { group: u32 },
}

/// Builds a counter-strategy witnessing that the initial condition fails.
/// `start` are the losing initial states the environment starts from (all the states of
/// one initial group under Slugs' semantics, one state under the robotics semantics);
/// `dead_group` is an initial group with no state at all (θs unsatisfiable for that x).
pub fn counter_strategy(
    g: &Graph,
    win: &Winning,
    names: &[String],
    start: &[u32],
    dead_group: Option<usize>,
) -> CounterStrategy {
    counter_play(g, win, names, start, dead_group).strategy
}

/// A counter-strategy with the graph's nodes it was built from.
#[derive(Clone, Debug)]
pub struct CounterPlay {
    /// The counter-strategy.
    pub strategy: CounterStrategy,
    /// Per node: the state of the graph (`u32::MAX` in dead ends).
    pub states: Vec<u32>,
    /// Per node: the choice node of the graph its environment move is (`u32::MAX` in
    /// dead ends and where no move exists).
    pub moves: Vec<u32>,
}

/// [`counter_strategy`], also saying which states and choice nodes of the graph each
/// node stands for.
pub fn counter_play(
    g: &Graph,
    win: &Winning,
    names: &[String],
    start: &[u32],
    dead_group: Option<usize>,
) -> CounterPlay {
    play(g, win, names, start, dead_group, true)
}

/// The nodes and moves of [`counter_play`] without the valuations of its nodes (their
/// `state` is empty and `env_move` none): for callers that read the graph's states and
/// choice nodes the play visits, not the strategy itself.
pub fn counter_walk(
    g: &Graph,
    win: &Winning,
    start: &[u32],
    dead_group: Option<usize>,
) -> CounterPlay {
    play(g, win, &[], start, dead_group, false)
}

/// The environment's counter-play; `detail`: with the nodes' valuations.
fn play(
    g: &Graph,
    win: &Winning,
    names: &[String],
    start: &[u32],
    dead_group: Option<usize>,
    detail: bool,
) -> CounterPlay {
    let assumptions = g.assumptions.len() as u32;
    let mut games: HashMap<(u32, u32), EnvGame> = HashMap::new();
    let mut ids: HashMap<CKey, u32> = HashMap::new();
    let mut nodes: Vec<CounterNode> = Vec::new();
    let mut todo: Vec<(CKey, u32)> = Vec::new();
    let n_env = g.n_env;
    let mut node_of = |key: CKey, nodes: &mut Vec<CounterNode>, todo: &mut Vec<(CKey, u32)>| {
        *ids.entry(key).or_insert_with(|| {
            let (words, width, dead, a, gl) = match key {
                CKey::Live { s, j, i, .. } => (g.states.get(s), g.n_vars, false, i, j),
                CKey::Dead { c } => (g.choice_move(c), n_env, true, 0, 0),
                CKey::DeadInit { group } => (&g.init[group as usize].env[..], n_env, true, 0, 0),
            };
            let state = if detail {
                bits(words, width)
            } else {
                Vec::new()
            };
            nodes.push(CounterNode {
                state,
                assumption: a,
                guarantee: gl,
                dead_end: dead,
                env_move: None,
                trans: Vec::new(),
            });
            let id = (nodes.len() - 1) as u32;
            todo.push((key, id));
            id
        })
    };
    let live = |s: u32| CKey::Live {
        s,
        k: win.removed_at[s as usize],
        j: win.blocked_goal[s as usize],
        i: 0,
    };
    let mut initial = Vec::new();
    let mut states: Vec<u32> = Vec::new();
    let mut moves: Vec<u32> = Vec::new();
    if let Some(grp) = dead_group {
        initial.push(node_of(
            CKey::DeadInit { group: grp as u32 },
            &mut nodes,
            &mut todo,
        ));
    }
    for &s in start {
        initial.push(node_of(live(s), &mut nodes, &mut todo));
    }
    let mut head = 0;
    while head < todo.len() {
        let (key, me) = todo[head];
        head += 1;
        // Nodes are numbered in the order they were queued, so node `me` is row `me`.
        states.push(u32::MAX);
        moves.push(u32::MAX);
        let CKey::Live { s, k, j, i } = key else {
            continue;
        };
        states[me as usize] = s;
        let game = games
            .entry((k, j))
            .or_insert_with(|| env_game(g, win, k as usize, j as usize));
        let c = game.attract[i as usize][s as usize];
        if c == u32::MAX {
            // Cannot happen for a losing state; leave it without a move so the checker
            // reports it.
            continue;
        }
        let mut trans = Vec::new();
        if g.edges(c).is_empty() {
            trans.push(node_of(CKey::Dead { c }, &mut nodes, &mut todo));
        }
        let js = &g.guarantees[j as usize];
        let je = &g.assumptions[i as usize];
        for e in g.edges(c) {
            let t = g.entry_target[e as usize];
            let next = if js.holds(c, e) {
                live(t)
            } else {
                let i2 = if je.holds(c, e) {
                    (i + 1) % assumptions
                } else {
                    i
                };
                CKey::Live { s: t, k, j, i: i2 }
            };
            trans.push(node_of(next, &mut nodes, &mut todo));
        }
        let node = &mut nodes[me as usize];
        node.env_move = detail.then(|| bits(g.choice_move(c), n_env));
        node.trans = trans;
        moves[me as usize] = c;
    }
    CounterPlay {
        strategy: CounterStrategy {
            variables: names.to_vec(),
            n_env,
            nodes,
            initial,
        },
        states,
        moves,
    }
}
