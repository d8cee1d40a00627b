//! Small hand-built games with known answers, shared by the tests of every solver
//! backend (the explicit `game` and the symbolic `bdd`), so each backend is held to the
//! same cases.

use crate::logic::{FormulaArena, NodeId, Vocabulary};
use crate::spec::{Line, Origin, Section, Spec};

/// Builds a spec over the named environment and system variables.
pub(crate) fn spec(env: &[&str], sys: &[&str], build: impl FnOnce(&mut Spec)) -> Spec {
    let vocab = Vocabulary::new(
        env.iter().map(|s| s.to_string()),
        sys.iter().map(|s| s.to_string()),
    )
    .expect("distinct names");
    let mut s = Spec {
        vocab,
        arena: FormulaArena::new(),
        ..Spec::default()
    };
    build(&mut s);
    s
}

/// Appends a formula to a section.
pub(crate) fn add(s: &mut Spec, sec: Section, f: NodeId) {
    s.section_mut(sec).push(Line {
        formula: f,
        origin: Origin::Generated,
    });
}

/// The variable `name`, primed or not.
pub(crate) fn v(s: &mut Spec, name: &str, primed: bool) -> NodeId {
    let id = s.vocab.get(name).expect("declared");
    s.arena.var(id, primed)
}

/// One small game: its name, the spec and the answers (Slugs semantics, robotics).
pub(crate) struct SmallGame {
    /// What the game shows.
    pub name: &'static str,
    /// The spec.
    pub spec: Spec,
    /// Realizable under (Slugs' default semantics, robotics semantics).
    pub answers: (bool, bool),
}

/// Every small game, with its known answers.
pub(crate) fn small_games() -> Vec<SmallGame> {
    let mut games = Vec::new();

    // GF a -> GF b with b' <-> a'.
    let s = spec(&["a"], &["b"], |s| {
        let (a, b) = (v(s, "a", true), v(s, "b", true));
        let f = s.arena.iff(b, a);
        add(s, Section::SysTrans, f);
        let a0 = v(s, "a", false);
        add(s, Section::EnvLiveness, a0);
        let b0 = v(s, "b", false);
        add(s, Section::SysLiveness, b0);
    });
    games.push(SmallGame {
        name: "copying_the_input_is_realizable",
        spec: s,
        answers: (true, true),
    });

    // b' <-> a' but the system must see b and !a together infinitely often.
    let s = spec(&["a"], &["b"], |s| {
        let (a, b) = (v(s, "a", true), v(s, "b", true));
        let f = s.arena.iff(b, a);
        add(s, Section::SysTrans, f);
        let (a0, b0) = (v(s, "a", false), v(s, "b", false));
        let na = s.arena.not(a0);
        let g = s.arena.and2(b0, na);
        add(s, Section::SysLiveness, g);
    });
    games.push(SmallGame {
        name: "goal_against_the_input_is_unrealizable",
        spec: s,
        answers: (false, false),
    });

    // The system waits for a: GF a -> GF (b & a) with b free.
    let s = spec(&["a"], &["b"], |s| {
        let a0 = v(s, "a", false);
        add(s, Section::EnvLiveness, a0);
        let (a0, b0) = (v(s, "a", false), v(s, "b", false));
        let g = s.arena.and2(a0, b0);
        add(s, Section::SysLiveness, g);
    });
    games.push(SmallGame {
        name: "fairness_assumption_makes_it_realizable",
        spec: s,
        answers: (true, true),
    });

    // b never changes and must be false; SYS_INIT leaves b free: only Slugs' semantics
    // (which lets the system choose b = false initially) succeeds.
    let s = spec(&["a"], &["b"], |s| {
        let (b0, b1) = (v(s, "b", false), v(s, "b", true));
        let keep = s.arena.iff(b1, b0);
        add(s, Section::SysTrans, keep);
        let b0 = v(s, "b", false);
        let nb = s.arena.not(b0);
        add(s, Section::SysLiveness, nb);
    });
    games.push(SmallGame {
        name: "semantics_differ_when_sys_init_leaves_outputs_free",
        spec: s,
        answers: (true, false),
    });

    // After a' the system has no legal reply: unrealizable.
    let s = spec(&["a"], &["b"], |s| {
        let a1 = v(s, "a", true);
        let na1 = s.arena.not(a1);
        add(s, Section::SysTrans, na1);
    });
    games.push(SmallGame {
        name: "system_deadlock_loses_and_environment_deadlock_wins",
        spec: s,
        answers: (false, false),
    });

    // The environment has no legal move at all: realizable.
    let s = spec(&["a"], &["b"], |s| {
        add(s, Section::EnvTrans, crate::logic::FALSE);
        add(s, Section::SysLiveness, crate::logic::FALSE);
    });
    games.push(SmallGame {
        name: "system_deadlock_loses_and_environment_deadlock_wins (2)",
        spec: s,
        answers: (true, true),
    });

    games
}
