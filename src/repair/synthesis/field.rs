//! The game synthesis-based repair works on: the spec's game with every precondition
//! dropped (the system may enter any state the hard constraints allow) and every
//! outcome an extra skill may take, explored once, and the [`Changes`] that carve the
//! current game out of it.
//!
//! Restricting postconditions removes environment moves; relaxing preconditions adds
//! system replies. Both only ever help the system, so the current game is the part of
//! the whole one reachable through the moves and replies the changes keep
//! ([`Graph::restrict_choices`]): no spec is encoded or explored again per round.

use crate::game::graph::explore_until;
use crate::game::restrict::{Filter, SubGame};
use crate::game::{BitSet, GameError, Graph, SolveOptions};
use crate::logic::{get_bit, NodeId, Program};
use crate::spec::Spec;
use hashbrown::{HashMap, HashSet};

/// No skill runs in a state.
pub const IDLE: u32 = u32::MAX;

/// A symbolic state or outcome: the values of the symbols Σ (the environment
/// variables the skills change), interned.
pub type Sym = u32;

/// What the field needs to know about the spec beyond its game.
pub struct FieldSpec {
    /// The spec with ρe as the game uses it and ρs hard only (the soft system lines,
    /// the preconditions, are in `soft_sys`).
    pub spec: Spec,
    /// The soft system lines, over `spec`'s arena (their conjunction is evaluated per
    /// reply).
    pub soft_sys: Vec<NodeId>,
    /// Soft environment lines that are not part of `spec`'s ρe (plain specs: a move of
    /// a state is one of the spec's own when they hold); empty when ρe holds them.
    pub soft_env: Vec<NodeId>,
    /// `[CHANGE_CONS]` (old outcome as current, new outcome as next), plain specs.
    pub change_cons: Option<NodeId>,
    /// `[NOT_ALLOWED_REPAIR]` (state as current, outcome as next), plain specs.
    pub not_allowed: Option<NodeId>,
    /// Spec positions of the skill variables (system variables), in order.
    pub skills: Vec<usize>,
    /// Per skill: whether it is an extra skill (its outcomes may be restricted one
    /// extra skill per round).
    pub extra: Vec<bool>,
    /// Per skill: whether its precondition may be relaxed.
    pub relaxable: Vec<bool>,
    /// Per skill: whether its outcomes may be restricted.
    pub restrictable: Vec<bool>,
    /// Whether the extra skills are fresh variables (a skill model's): then every use
    /// of one is a new skill. Otherwise they are the spec's own skills, changeable.
    pub fresh: bool,
    /// Spec positions of the symbols Σ (the other environment variables are the
    /// user's, R: never restricted).
    pub symbols: Vec<usize>,
}

/// The changes made so far, over symbolic states: a skill's outcomes are defined over
/// Σ, so a change holds for every value of the user variables R, now and next.
#[derive(Clone, Debug, Default)]
pub struct Changes {
    /// (state, skill) → the outcomes kept (sorted): restricted postconditions.
    pub restricted: HashMap<(Sym, u32), Vec<Sym>>,
    /// (state, skill): states added to a skill's precondition.
    pub relaxed: HashSet<(Sym, u32)>,
    /// (state, extra skill) that may not be entered (found in earlier suggestions).
    pub no_extra_at: HashSet<(Sym, u32)>,
    /// (state, skill) that may not be relaxed again.
    pub no_relax: HashSet<(Sym, u32)>,
    /// (state, skill) whose outcomes may not be restricted again.
    pub no_restrict: HashSet<(Sym, u32)>,
}

/// The explored whole game and what the changes are stated over.
pub struct Field {
    /// The whole game.
    pub graph: Graph,
    /// What it was built from.
    pub fs: FieldSpec,
    /// Per state: the skill running (index into `fs.skills`), or [`IDLE`].
    pub running: Vec<u32>,
    /// Per state: its symbolic part.
    pub state_sym: Vec<Sym>,
    /// Per reply set: the symbolic part of its move.
    pub set_sym: Vec<Sym>,
    /// The symbolic values, as packed words with only Σ's bits.
    pub syms: Vec<Vec<u64>>,
    /// Per choice node: its move is one of the spec's own.
    own_move: BitSet,
    /// Per choice node: its move is an outcome an extra skill may take instead of its
    /// own ones (`[CHANGE_CONS]`).
    new_move: BitSet,
    /// Per choice node: repair may change this move (`[NOT_ALLOWED_REPAIR]`).
    changeable: BitSet,
    /// Per choice node: which evaluation of the soft system lines its replies use.
    variant: Vec<u32>,
    /// Per variant: the entries where the soft system lines hold.
    soft_ok: Vec<BitSet>,
    /// The states of each (symbolic state, skill).
    pub by_key: HashMap<(Sym, u32), Vec<u32>>,
    /// Per state: the spec's own preconditions let the system enter it from some
    /// choice node.
    enterable: BitSet,
}

/// Σ's bits of a packed state.
fn sym_words(words: &[u64], symbols: &[usize]) -> Vec<u64> {
    let mut out = vec![0u64; words.len()];
    for &i in symbols {
        if get_bit(words, i) {
            out[i / 64] |= 1 << (i % 64);
        }
    }
    out
}

/// Interns symbolic values.
#[derive(Default)]
struct SymTable {
    values: Vec<Vec<u64>>,
    ids: HashMap<Vec<u64>, Sym>,
}

impl SymTable {
    fn intern(&mut self, v: Vec<u64>) -> Sym {
        if let Some(&id) = self.ids.get(&v) {
            return id;
        }
        let id = self.values.len() as Sym;
        self.ids.insert(v.clone(), id);
        self.values.push(v);
        id
    }
}

/// A conjunction compiled for evaluation on packed (current, next) states.
fn compile_all(spec: &mut Spec, lines: &[NodeId]) -> Program {
    let root = spec.arena.and(lines.iter().copied());
    Program::compile(&spec.arena, root)
}

impl Field {
    /// Explores the whole game of `fs` within the limits of `opts`.
    pub fn build(mut fs: FieldSpec, opts: &SolveOptions) -> Result<Field, GameError> {
        let graph = explore_until(
            &fs.spec,
            opts.max_states,
            opts.max_graph_bytes,
            opts.deadline,
        )?;
        let n_states = graph.n_states();
        let mut table = SymTable::default();
        let running: Vec<u32> = (0..n_states as u32)
            .map(|s| {
                let w = graph.states.get(s);
                (0..fs.skills.len())
                    .find(|&k| get_bit(w, fs.skills[k]))
                    .map_or(IDLE, |k| k as u32)
            })
            .collect();
        let state_sym: Vec<Sym> = (0..n_states as u32)
            .map(|s| table.intern(sym_words(graph.states.get(s), &fs.symbols)))
            .collect();
        let set_sym: Vec<Sym> = (0..graph.n_sets())
            .map(|r| {
                let w = graph.states.words();
                table.intern(sym_words(&graph.set_move[r * w..][..w], &fs.symbols))
            })
            .collect();
        let soft_sys = compile_all(&mut fs.spec, &fs.soft_sys.clone());
        let (variant, soft_ok) = soft_replies(&graph, &mut fs, &soft_sys);
        let moves = Moves::classify(&graph, &mut fs, &running);
        let mut by_key: HashMap<(Sym, u32), Vec<u32>> = HashMap::new();
        for s in 0..n_states {
            by_key
                .entry((state_sym[s], running[s]))
                .or_default()
                .push(s as u32);
        }
        let mut enterable = BitSet::new(n_states);
        for c in 0..graph.n_choices() as u32 {
            let r = graph.choice_set[c as usize];
            for e in graph.entries(r) {
                if soft_ok[variant[c as usize] as usize].contains(e as usize) {
                    enterable.insert(graph.entry_target[e as usize] as usize);
                }
            }
        }
        Ok(Field {
            enterable,
            by_key,
            own_move: moves.own,
            new_move: moves.new,
            changeable: moves.changeable,
            variant,
            soft_ok,
            graph,
            fs,
            running,
            state_sym,
            set_sym,
            syms: table.values,
        })
    }

    /// The symbolic state and skill of state `s`.
    pub fn key(&self, s: u32) -> (Sym, u32) {
        (self.state_sym[s as usize], self.running[s as usize])
    }

    /// The symbolic outcome of choice node `c`'s move.
    pub fn move_sym(&self, c: u32) -> Sym {
        self.set_sym[self.graph.choice_set[c as usize] as usize]
    }

    /// Whether repair may change choice node `c`'s move.
    pub fn changeable(&self, c: u32) -> bool {
        self.changeable.contains(c as usize)
    }

    /// Whether choice node `c`'s move is one of the spec's own.
    pub fn own(&self, c: u32) -> bool {
        self.own_move.contains(c as usize)
    }

    /// The current game's moves and entries under `ch`, evaluated once.
    pub fn masks(&self, ch: &Changes) -> Masks {
        let g = &self.graph;
        let mut moves = BitSet::new(g.n_choices());
        let mut enter = BitSet::new(g.n_states());
        let mut blocked = BitSet::new(g.n_states());
        for s in 0..g.n_states() as u32 {
            let (sym, k) = self.key(s);
            let extra = k != IDLE && self.fs.extra[k as usize];
            let kept = ch.restricted.get(&(sym, k));
            for c in g.choices(s) {
                let base = self.own(c) || (extra && self.new_move.contains(c as usize));
                let ok = base
                    && kept.is_none_or(|kept| {
                        !self.changeable(c) || kept.binary_search(&self.move_sym(c)).is_ok()
                    });
                if ok {
                    moves.insert(c as usize);
                }
            }
            if g.choices(s).is_empty() || (extra && ch.no_extra_at.contains(&(sym, k))) {
                blocked.insert(s as usize);
            }
            if ch.relaxed.contains(&(sym, k)) {
                enter.insert(s as usize);
            }
        }
        Masks {
            moves,
            enter,
            blocked,
        }
    }

    /// Whether the current game with masks `m` lets the system enter the target of
    /// entry `e` from choice node `c` (its skill's precondition holds there, as the
    /// spec has it or relaxed; a state without an environment move is no skill's
    /// state, and is never entered).
    pub fn kept_reply(&self, m: &Masks, c: u32, e: u32) -> bool {
        let t = self.graph.entry_target[e as usize] as usize;
        !m.blocked.contains(t)
            && (m.enter.contains(t)
                || self.soft_ok[self.variant[c as usize] as usize].contains(e as usize))
    }

    /// The symbolic outcomes the masks give the states of `key` (sorted).
    pub fn kept_outcomes(&self, m: &Masks, key: (Sym, u32)) -> Vec<Sym> {
        self.outcomes_where(key, &|c| m.keeps_move(c))
    }

    /// Whether the spec's own preconditions let the system enter `t` from some
    /// choice node.
    pub fn originally_enterable(&self, t: u32) -> bool {
        self.enterable.contains(t as usize)
    }

    /// The symbolic outcomes the spec itself gives the states of `key` (sorted).
    pub fn own_outcomes(&self, key: (Sym, u32)) -> Vec<Sym> {
        self.outcomes_where(key, &|c| self.own(c))
    }

    /// The symbolic outcomes of the moves `keep` keeps at the states of `key` (sorted).
    fn outcomes_where(&self, key: (Sym, u32), keep: &dyn Fn(u32) -> bool) -> Vec<Sym> {
        let mut out: Vec<Sym> = self.by_key.get(&key).map_or_else(Vec::new, |states| {
            states
                .iter()
                .flat_map(|&s| self.graph.choices(s))
                .filter(|&c| keep(c))
                .map(|c| self.move_sym(c))
                .collect()
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The current game with masks `m`, every state of the whole game kept (ids
    /// unchanged): its winning region covers the states no play reaches yet, where
    /// changes may start.
    pub fn current(&self, m: &Masks) -> SubGame {
        let keep_choice = |c: u32| m.keeps_move(c);
        let variant = |c: u32| self.variant[c as usize];
        let entries = |c: u32, out: &mut Vec<u32>| {
            let r = self.graph.choice_set[c as usize];
            out.extend(self.graph.entries(r).filter(|&e| self.kept_reply(m, c, e)));
        };
        self.graph.restrict_choices(
            &Filter {
                keep_choice: &keep_choice,
                variant: &variant,
                entries: &entries,
            },
            true,
        )
    }
}

/// What a set of changes keeps of the field, as bit sets: the moves, the states that
/// may be entered whatever the soft system lines say (relaxed), and the states that may
/// not be entered (no environment move, or an extra skill forbidden there).
pub struct Masks {
    moves: BitSet,
    enter: BitSet,
    blocked: BitSet,
}

impl Masks {
    /// Whether choice node `c` is kept.
    pub fn keeps_move(&self, c: u32) -> bool {
        self.moves.contains(c as usize)
    }
}

/// Per choice node the variant of its replies' soft evaluation (the soft system lines'
/// current variables, interned), and per variant the entries where they hold.
fn soft_replies(graph: &Graph, fs: &mut FieldSpec, soft: &Program) -> (Vec<u32>, Vec<BitSet>) {
    let mut current: Vec<usize> = Vec::new();
    for &l in &fs.soft_sys {
        for (v, primed) in fs.spec.arena.support(l) {
            if !primed && !current.contains(&v.index()) {
                current.push(v.index());
            }
        }
    }
    let mut table = SymTable::default();
    let mut variant = Vec::with_capacity(graph.n_choices());
    let mut soft_ok: Vec<BitSet> = Vec::new();
    let mut scratch = Vec::new();
    let mut done: HashSet<(u32, u32)> = HashSet::new();
    for c in 0..graph.n_choices() as u32 {
        let s = graph.choice_state[c as usize];
        let cur = graph.states.get(s);
        let id = table.intern(sym_words(cur, &current));
        if id as usize == soft_ok.len() {
            soft_ok.push(BitSet::new(graph.n_entries()));
        }
        variant.push(id);
        let r = graph.choice_set[c as usize];
        if !done.insert((id, r)) {
            continue;
        }
        for e in graph.entries(r) {
            let next = graph.states.get(graph.entry_target[e as usize]);
            if soft.eval(cur, next, &mut scratch) {
                soft_ok[id as usize].insert(e as usize);
            }
        }
    }
    (variant, soft_ok)
}

/// The classification of the whole game's environment moves.
struct Moves {
    own: BitSet,
    new: BitSet,
    changeable: BitSet,
}

impl Moves {
    /// Which moves are the spec's own (its soft environment lines hold), which are new
    /// outcomes an extra skill may take (`[CHANGE_CONS]` from one of the state's own
    /// moves, changing the state), and which repair may change
    /// (`[NOT_ALLOWED_REPAIR]`).
    fn classify(graph: &Graph, fs: &mut FieldSpec, running: &[u32]) -> Moves {
        let n = graph.n_choices();
        let mut scratch = Vec::new();
        let soft_env = fs.soft_env.clone();
        let own_prog = (!soft_env.is_empty()).then(|| compile_all(&mut fs.spec, &soft_env));
        let change = fs.change_cons.map(|f| Program::compile(&fs.spec.arena, f));
        let allowed = fs.not_allowed.map(|f| Program::compile(&fs.spec.arena, f));
        let mut own = BitSet::new(n);
        let mut new = BitSet::new(n);
        let mut changeable = BitSet::new(n);
        for s in 0..graph.n_states() as u32 {
            let cur = graph.states.get(s);
            let cs: Vec<u32> = graph.choices(s).collect();
            for &c in &cs {
                let mv = graph.choice_move(c);
                if own_prog
                    .as_ref()
                    .is_none_or(|p| p.eval(cur, mv, &mut scratch))
                {
                    own.insert(c as usize);
                }
                if allowed
                    .as_ref()
                    .is_none_or(|p| p.eval(cur, mv, &mut scratch))
                {
                    changeable.insert(c as usize);
                }
            }
            let Some(change) = &change else { continue };
            if running[s as usize] == IDLE || !fs.extra[running[s as usize] as usize] {
                continue;
            }
            for &c in &cs {
                let mv = graph.choice_move(c);
                let moves_state = fs
                    .symbols
                    .iter()
                    .any(|&i| get_bit(cur, i) != get_bit(mv, i));
                if own.contains(c as usize) || !changeable.contains(c as usize) || !moves_state {
                    continue;
                }
                let near = cs.iter().any(|&o| {
                    own.contains(o as usize) && change.eval(graph.choice_move(o), mv, &mut scratch)
                });
                if near {
                    new.insert(c as usize);
                }
            }
        }
        Moves {
            own,
            new,
            changeable,
        }
    }
}
