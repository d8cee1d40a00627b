//! Whether a spec is realizable only because its environment cannot play: `[ENV_INIT]`
//! unsatisfiable, or no initial state from which the environment can keep its own
//! assumptions (safety and liveness) whatever the system does; and whether it is
//! *well-separated* (Maoz and Ringert's term): the environment can keep its
//! assumptions from every reachable state.
//!
//! The environment's game is played on the explored game graph: at a state the
//! environment picks a move (a choice node), the system any legal reply. A state
//! without moves breaks the environment's safety; a move without replies ends the play
//! by the system's fault, which leaves the environment's assumptions kept. Keeping
//! every assumption infinitely often is a generalised Büchi objective:
//! `νZ. ⋂_i μY. ∃c ∀e: (J_i(c, e) ∧ t(e) ∈ Z) ∨ t(e) ∈ Y`.

use crate::game::{self, BitSet, Deadline, GameError, Graph};
use crate::logic::enumerate::{Enumerator, Target, Workspace};
use crate::logic::VarId;
use crate::spec::{Section, Spec};

/// What the vacuity check found.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Vacuity {
    /// `[ENV_INIT]` allows no initial values at all.
    pub env_init_unsatisfiable: bool,
    /// Reachable states from which the environment cannot keep its assumptions.
    pub env_losing_states: usize,
    /// Reachable states.
    pub states: usize,
    /// Whether no initial state lets the environment keep its assumptions (with an
    /// unsatisfiable `[ENV_INIT]`, true).
    pub vacuous: bool,
}

impl Vacuity {
    /// Well-separated: the environment can keep its assumptions from every reachable
    /// state.
    pub fn well_separated(&self) -> bool {
        !self.env_init_unsatisfiable && self.env_losing_states == 0
    }

    /// One line for people, or `None` when there is nothing to say.
    pub fn warning(&self) -> Option<String> {
        if self.env_init_unsatisfiable {
            Some("warning: [ENV_INIT] allows no initial values: the spec is realizable only because the environment cannot start".into())
        } else if self.vacuous {
            Some(format!("warning: from every initial state the system can force the environment to break its own assumptions ([ENV_TRANS], [ENV_LIVENESS]; {} of {} reachable states): the spec may be realizable only because of that, not by meeting its goals", self.env_losing_states, self.states))
        } else if self.env_losing_states > 0 {
            Some(format!("warning: not well-separated: from {} of {} reachable states the system can force the environment to break its own assumptions", self.env_losing_states, self.states))
        } else {
            None
        }
    }
}

/// Checks `spec` (exploring its game under the given limits).
pub fn check(
    spec: &Spec,
    max_states: usize,
    max_bytes: usize,
    deadline: Option<Deadline>,
) -> Result<Vacuity, GameError> {
    if !env_init_satisfiable(spec) {
        return Ok(Vacuity {
            env_init_unsatisfiable: true,
            env_losing_states: 0,
            states: 0,
            vacuous: true,
        });
    }
    let g = game::graph::explore_until(spec, max_states, max_bytes, deadline)?;
    let z = env_winning(&g, deadline).ok_or(GameError::TimeLimit {
        phase: "checking the environment's assumptions",
        states: g.n_states(),
        edges: g.n_choices(),
        limit: deadline.map(|d| d.limit).unwrap_or_default(),
    })?;
    let any_initial = g
        .init
        .iter()
        .flat_map(|grp| grp.states.iter())
        .any(|&s| z.contains(s as usize));
    Ok(Vacuity {
        env_init_unsatisfiable: false,
        env_losing_states: g.n_states() - z.count(),
        states: g.n_states(),
        vacuous: !any_initial,
    })
}

/// Whether some environment valuation satisfies `[ENV_INIT]`.
fn env_init_satisfiable(spec: &Spec) -> bool {
    let vars: Vec<VarId> = spec.vocab.env_vars().collect();
    let words = spec.vocab.words();
    let lines = spec.formulas(Section::EnvInit);
    // Lines over system variables are read with them false: only a line over the
    // environment's own variables can make the start impossible by itself.
    let lines: Vec<_> = lines
        .into_iter()
        .filter(|&f| {
            spec.arena
                .support(f)
                .iter()
                .all(|(v, _)| spec.vocab.player(*v) == crate::logic::Player::Env)
        })
        .collect();
    let e = Enumerator::new(&spec.arena, &lines, vars, Target::Current, words);
    let zero = vec![0u64; words];
    let mut found = false;
    e.for_each(&zero, &zero, &mut Workspace::default(), &mut |_| {
        found = true;
        false
    });
    found
}

/// The states from which the environment keeps its assumptions; `None` past the
/// deadline.
fn env_winning(g: &Graph, deadline: Option<Deadline>) -> Option<BitSet> {
    let n = g.n_states();
    let mut z = BitSet::full(n);
    loop {
        let mut next = BitSet::full(n);
        for i in 0..g.assumptions.len() {
            next.intersect_with(&reach(g, &z, i, deadline)?);
        }
        if next == z {
            return Some(z);
        }
        z = next;
    }
}

/// `μY. ∃c ∀e: (J_i(c, e) ∧ t(e) ∈ Z) ∨ t(e) ∈ Y`.
fn reach(g: &Graph, z: &BitSet, i: usize, deadline: Option<Deadline>) -> Option<BitSet> {
    let label = &g.assumptions[i];
    let mut y = BitSet::new(g.n_states());
    loop {
        if deadline.is_some_and(|d| d.passed()) {
            return None;
        }
        let mut grew = false;
        for s in 0..g.n_states() as u32 {
            if y.contains(s as usize) {
                continue;
            }
            let forced = g.choices(s).any(|c| {
                g.edges(c).all(|e| {
                    let t = g.entry_target[e as usize] as usize;
                    y.contains(t) || (z.contains(t) && label.holds(c, e))
                })
            });
            if forced {
                y.insert(s as usize);
                grew = true;
            }
        }
        if !grew {
            return Some(y);
        }
    }
}
