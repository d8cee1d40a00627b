//! One round of synthesis-based repair on the current game and its winning region Z
//! (paper section 6.2): Algorithm 2, restrictPostconditions, for the existing skills and
//! one extra skill, and relaxPreconditions.

use super::field::{Changes, Field, Masks, Sym, IDLE};
use crate::game::fixpoint::{mu_y, Winning};
use crate::game::restrict::SubGame;
use crate::game::{BitSet, Graph};
use hashbrown::HashMap;

/// The current game solved: the region Algorithm 2 grows, over the whole game's states,
/// and which choice nodes reach it.
pub struct Solved {
    /// Z: the current game's winning region; while that is empty, the iterate at which
    /// the fixpoint first fails (`region`).
    pub z: BitSet,
    /// R1 (Algorithm 2, line 1): the whole game's choice nodes that the current game
    /// keeps and at which it lets the system reply into Z.
    pub r1: BitSet,
    /// Per choice node: whether the current game has it (reachable).
    pub has_choice: BitSet,
}

impl Solved {
    /// Z and R1 of the current game `sub` of `field` with masks `m`, solved as `win`.
    pub fn new(field: &Field, m: &Masks, sub: &SubGame, win: &Winning) -> Solved {
        let g = &field.graph;
        let region = region(&sub.graph, win);
        let mut z = BitSet::new(g.n_states());
        for i in region.iter() {
            z.insert(sub.state_of[i] as usize);
        }
        let mut r1 = BitSet::new(g.n_choices());
        for c in 0..g.n_choices() as u32 {
            if !m.keeps_move(c) {
                continue;
            }
            let r = g.choice_set[c as usize];
            if g.entries(r).any(|e| {
                z.contains(g.entry_target[e as usize] as usize) && field.kept_reply(m, c, e)
            }) {
                r1.insert(c as usize);
            }
        }
        let mut has_choice = BitSet::new(g.n_choices());
        for &c in &sub.choice_of {
            has_choice.insert(c as usize);
        }
        Solved { z, r1, has_choice }
    }

    /// Whether state `t` of the whole game is in Z.
    fn winning(&self, t: u32) -> bool {
        self.z.contains(t as usize)
    }
}

/// The region Algorithm 2 grows in game `g` solved as `win`: the winning region when it
/// is not empty. Otherwise, as the repair tool of Pacheck et al. computes it, Z is
/// narrowed goal after goal (Z := Y_j(Z), from every state) and the last Z before some
/// Y_j is empty is taken: the states from which the goals before j can be reached,
/// which repair must connect to goal j.
fn region(g: &Graph, win: &Winning) -> BitSet {
    // States without an environment move win vacuously and cannot be entered.
    let live = |mut b: BitSet| {
        for s in 0..g.n_states() as u32 {
            if g.choices(s).is_empty() {
                b.remove(s as usize);
            }
        }
        b
    };
    let z = live(win.z.clone());
    if z.count() > 0 {
        return z;
    }
    let mut z = live(BitSet::full(g.n_states()));
    for _ in 0..=g.n_states() {
        let before = z.clone();
        for j in 0..g.guarantees.len() {
            let y = live(mu_y(g, &z, j, false).0);
            if y.count() == 0 {
                return z;
            }
            z = y;
        }
        if z == before {
            break;
        }
    }
    z
}

/// restrictPostconditions (Algorithm 2): R2 = the states outside Z with a move in R1
/// (lines 2–3) that run an existing skill or `modify`, the one extra skill changed
/// this round (line 4); their outcomes are cut to those in R1 (line 5), per symbolic
/// state and skill, every value of the user variables kept (lines 6–7). Returns
/// whether anything changed.
pub fn restrict_postconditions(
    field: &Field,
    ch: &mut Changes,
    m: &Masks,
    solved: &Solved,
    modify: Option<u32>,
) -> bool {
    let g = &field.graph;
    let r1 = &solved.r1;
    let mut kept: HashMap<(Sym, u32), Vec<Sym>> = HashMap::new();
    for s in 0..g.n_states() as u32 {
        if solved.z.contains(s as usize) {
            continue;
        }
        let key = field.key(s);
        let k = key.1;
        if k == IDLE || !field.fs.restrictable[k as usize] || ch.no_restrict.contains(&key) {
            continue;
        }
        if field.fs.extra[k as usize] && Some(k) != modify {
            continue;
        }
        if !g.choices(s).any(|c| r1.contains(c as usize)) {
            continue;
        }
        let out = kept.entry(key).or_default();
        for c in g.choices(s).filter(|&c| m.keeps_move(c)) {
            if r1.contains(c as usize) || !field.changeable(c) {
                out.push(field.move_sym(c));
            }
        }
    }
    let mut changed = false;
    for (key, mut out) in kept {
        out.sort_unstable();
        out.dedup();
        let now = field.kept_outcomes(m, key);
        if out.len() >= now.len() || !leaves_every_state_a_move(field, m, key, &out) {
            continue;
        }
        ch.restricted.insert(key, out);
        changed = true;
    }
    changed
}

/// Whether every state of `key` keeps a move when its outcomes are cut to `out`.
fn leaves_every_state_a_move(field: &Field, m: &Masks, key: (Sym, u32), out: &[Sym]) -> bool {
    field.by_key.get(&key).is_none_or(|states| {
        states.iter().all(|&s| {
            field.graph.choices(s).any(|c| {
                m.keeps_move(c)
                    && (!field.changeable(c) || out.binary_search(&field.move_sym(c)).is_ok())
            })
        })
    })
}

/// relaxPreconditions: adds to a skill's precondition the symbolic states where the
/// spec forbids entering it, the current game could enter it (a choice node it has
/// replies there under the hard constraints) and every outcome lands where the system
/// can reply into Z, for every value of the user variables. Returns whether anything
/// changed.
pub fn relax_preconditions(field: &Field, ch: &mut Changes, solved: &Solved) -> bool {
    let m = field.masks(ch);
    let mut add = Vec::new();
    for (&key, states) in &field.by_key {
        let k = key.1;
        if k == IDLE
            || !field.fs.relaxable[k as usize]
            || ch.relaxed.contains(&key)
            || ch.no_relax.contains(&key)
        {
            continue;
        }
        if states.iter().any(|&u| field.originally_enterable(u))
            || !states
                .iter()
                .all(|&u| field.graph.choices(u).any(|c| field.changeable(c)))
        {
            continue;
        }
        let reachable = states.iter().any(|&u| {
            field.graph.incoming(u).iter().any(|&e| {
                let r = field.graph.entry_set[e as usize];
                field
                    .graph
                    .users(r)
                    .iter()
                    .any(|&c| solved.has_choice.contains(c as usize))
            })
        });
        if reachable && states.iter().all(|&u| lands_winning(field, &m, solved, u)) {
            add.push(key);
        }
    }
    let changed = !add.is_empty();
    ch.relaxed.extend(add);
    changed
}

/// Whether state `u` has a move and every move of it in the current game has a reply
/// into Z.
fn lands_winning(field: &Field, m: &Masks, solved: &Solved, u: u32) -> bool {
    let g = &field.graph;
    let mut any = false;
    for c in g.choices(u).filter(|&c| m.keeps_move(c)) {
        any = true;
        let r = g.choice_set[c as usize];
        let ok = g
            .entries(r)
            .any(|e| field.kept_reply(m, c, e) && solved.winning(g.entry_target[e as usize]));
        if !ok {
            return false;
        }
    }
    any
}
