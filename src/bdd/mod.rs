//! The symbolic backend: the same [`Spec`] solved with BDDs, for state spaces too big to
//! enumerate (grids, counters) where the explicit solver's graph would not fit.
//!
//! It follows Slugs: current and next copies of every variable interleaved in the order
//! (environment variables first), the safety sections as monolithic transition
//! relations, the controllable predecessor by and-exists and renaming, and Slugs'
//! transition-based fixpoint `νZ. ∩_j μY. ∪_i νX. cox((Js_j ∧ Z') ∨ Y' ∨ (¬Je_i ∧ X'))`
//! (see [`crate::game::fixpoint`] for the explicit twin). The winning region is computed
//! over every valuation, not only the reachable ones; realizability under either
//! initial-state semantics is decided exactly as the explicit solver decides it.

mod biodivine;
pub mod counter;
pub mod extract;
pub mod manager;
pub mod order;
mod oxidd_mgr;
mod probe;
pub mod sift;

pub use biodivine::Biodivine;
pub use manager::{Manager, Quant};
pub use oxidd_mgr::{Oxidd, ReorderStats, Reordering, FIRST_REORDER, SIFT_SHARE};
pub use probe::{choose_layout, Layout, LayoutProbe, Verdict, PROBE_STORES, UNPROBED_VARS};

use crate::logic::{FormulaArena, Node, NodeId, Player};
use crate::solution::{Deadline, InitSemantics, Solution, SolveOptions, SolveStats};
use crate::spec::{Section, Spec};
use std::time::{Duration, Instant};

/// Why the symbolic solver could not answer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BddError {
    /// More variables than the BDD library can number.
    #[error("too many variables for the BDD backend: {0}")]
    TooManyVariables(usize),
    /// The BDD library ran out of nodes (internal: [`solve_on`] retries with a larger
    /// node store, and reports [`BddError::NodeLimit`] when none is allowed).
    #[error("the BDD backend ran out of memory")]
    OutOfMemory,
    /// The largest node store `--max-memory` allows was full.
    #[error("{}", node_limit_message(*nodes, *limit_bytes))]
    NodeLimit {
        /// Nodes of the last store tried (0: not even the smallest fits the budget).
        nodes: usize,
        /// The budget in force, in bytes.
        limit_bytes: usize,
    },
    /// `SolveOptions::deadline` passed.
    #[error("time limit reached while {phase} (limit --time-limit {})", limit.as_secs_f64())]
    TimeLimit {
        /// What was running (`building the BDDs`, `solving the game with BDDs`,
        /// `extracting the strategy`).
        phase: &'static str,
        /// The limit in force.
        limit: Duration,
    },
    /// A counter-strategy would have more nodes than `--max-states` allows.
    #[error("state limit reached: the counter-strategy has more than {limit} nodes (limit --max-states {limit})")]
    StateLimit {
        /// The limit in force.
        limit: usize,
    },
    /// Something the BDD backend does not do (yet).
    #[error("not supported by the BDD backend: {0}")]
    Unsupported(String),
}

/// Solves `spec` symbolically. With `opts.strategy` a realizable spec gets an explicit
/// strategy (see [`extract`]; its size follows the reachable part), with
/// `opts.counter_strategy` an unrealizable one a counter-strategy (see [`counter`]; at
/// most `opts.max_states` nodes); either makes the fixpoint complete (no early stop),
/// so that `stats.winning_states` is the exact size of the winning region.
pub fn solve(spec: &Spec, opts: &SolveOptions) -> Result<Solution, BddError> {
    solve_on(Library::default(), spec, opts)
}

/// [`solve`], and with `opts.regions` also the sizes of both players' winning
/// regions ([`Regions`]).
pub fn solve_regions(
    spec: &Spec,
    opts: &SolveOptions,
) -> Result<(Solution, Option<Regions>), BddError> {
    solve_full_on(Library::default(), spec, opts)
}

/// [`solve_regions`] with a layout already chosen by [`choose_layout`].
pub fn solve_regions_in(
    spec: &Spec,
    opts: &SolveOptions,
    layout: Layout,
) -> Result<(Solution, Option<Regions>), BddError> {
    solve_layout_on(
        Library::default(),
        spec,
        opts,
        Some(layout),
        Reordering::default(),
    )
}

/// How many states each player wins, counted two ways: over the states reachable from
/// the initial states (θe ∧ θs) by moves both safety sections allow, which are exactly
/// the states the explicit solver explores (so `env_winning` equals its
/// `states - winning_states`), and over all valuations of the variables.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Regions {
    /// What `states`, `sys_winning` and `env_winning` count: `reachable states`.
    pub counted_over: &'static str,
    /// Reachable states.
    pub states: f64,
    /// Reachable states the system wins from.
    pub sys_winning: f64,
    /// Reachable states the environment wins from (the complement of the system's:
    /// GR(1) games are determined).
    pub env_winning: f64,
    /// All valuations, 2^n.
    pub all_states: f64,
    /// Valuations the environment wins from.
    pub env_winning_all: f64,
}

/// The states reachable from θe ∧ θs under ρe ∧ ρs (forward image to a fixpoint).
pub fn reachable<M: Manager>(m: &M, g: &Game<M>) -> Result<M::F, BddError> {
    const PHASE: &str = "counting reachable states with BDDs";
    let trans = m.and(&g.env_safety, &g.sys_safety)?;
    let mut reach = m.and(&g.env_init, &g.sys_init)?;
    let mut frontier = reach.clone();
    while !m.is_false(&frontier) {
        g.check(PHASE)?;
        let step = m.and_exists(&frontier, &trans, Quant::CurEnv)?;
        let step = m.exists(&step, Quant::CurSys)?;
        let next = m.to_cur(&step)?;
        let nr = m.not(&reach)?;
        frontier = m.and(&next, &nr)?;
        reach = m.or(&reach, &frontier)?;
    }
    Ok(reach)
}

/// The BDD libraries the backend can run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Library {
    /// OxiDD (the default: a shared unique table and apply cache, fused and-exists).
    #[default]
    Oxidd,
    /// biodivine-lib-bdd (kept for cross-checking the manager layer).
    Biodivine,
}

/// The largest OxiDD node store, where a run goes when it outgrows its first (OxiDD's
/// store has a fixed size): a run whose live nodes pass half its store starts again
/// in a larger one (from the order sifting reached), since near capacity OxiDD
/// collects garbage over and over (each collection clears the apply cache). The
/// restart goes straight to the largest store the budget allows, up to this: a
/// fixpoint that outgrew the first store is a heavy one, a larger apply cache pays on
/// it (a quarter of the store, `oxidd_mgr::CACHE_SHARE`; Cinderella's large rungs ran
/// markedly faster in 64 Mi nodes than in 16 Mi), and every further restart would
/// repeat the work done so far. Pages of the store are only resident once used.
const LARGEST_STORE: usize = 1 << 26;

/// Bytes one OxiDD node costs with its share of the unique table and of the apply
/// cache: measured as the peak RSS over the store size on factory_assembly_9x3 with a
/// cache as large as the store (643 MB at 16 Mi nodes, ~40 bytes), rounded up; with
/// the quarter-size cache a store costs less, so budgets computed with it are safe.
pub const BYTES_PER_NODE: usize = 48;

/// The node stores to try, smallest first, for a spec of `n` variables under a budget
/// of `limit_bytes`: a first one by the number of variables, then what the budget
/// allows up to [`LARGEST_STORE`] (a budget below the first size gives one store of
/// what it allows).
///
/// The first store is small because collecting garbage and entering a sifting pass
/// cost time in proportion to the store, not to the live nodes: GenBuf's live nodes
/// stay in the tens of thousands, and in a 16 Mi-node store its collections (each
/// clearing a 4 Mi-entry cache) cost more than the fixpoint between them.
fn capacities(n: usize, limit_bytes: usize) -> Vec<usize> {
    let allowed = limit_bytes / BYTES_PER_NODE;
    // Small specs (the fuzzer's, the differential tests', the 8x8 grids): allocating
    // a large store costs more than solving them.
    let first = if n <= 16 { 1 << 16 } else { 1 << 20 };
    if allowed < first {
        // Below a few thousand nodes not even the variables and cubes fit.
        return if allowed >= 1 << 12 {
            vec![allowed]
        } else {
            vec![]
        };
    }
    let largest = allowed.min(LARGEST_STORE);
    std::iter::once(first)
        .chain((largest > first).then_some(largest))
        .collect()
}

/// [`Game::joint_is_small`]'s bound on `|ρe ∧ ρs| / |ρs|`. Under the probed orders the
/// ratio is 1.1-1.8 on AMBA and GenBuf, 0.4-3.6 on Cinderella (selectors first; all
/// rungs join), 8.5-10.5 on moving obstacle (no difference either way) and 80-900 on
/// factory (joining costs several times its fixpoint).
pub const JOINT_FACTOR: usize = 4;

/// The time-limit error of `phase` if `deadline` has passed.
pub(crate) fn check_deadline(
    deadline: Option<Deadline>,
    phase: &'static str,
) -> Result<(), BddError> {
    match deadline {
        Some(d) if d.passed() => Err(BddError::TimeLimit {
            phase,
            limit: d.limit,
        }),
        _ => Ok(()),
    }
}

/// [`solve`] on a chosen library.
pub fn solve_on(lib: Library, spec: &Spec, opts: &SolveOptions) -> Result<Solution, BddError> {
    solve_full_on(lib, spec, opts).map(|(s, _)| s)
}

/// [`solve_regions`] on a chosen library. With OxiDD, `opts.max_graph_bytes` bounds the node
/// store ([`BddError::NodeLimit`] beyond it, never an out-of-memory kill);
/// `opts.deadline` is looked at between BDD operations ([`BddError::TimeLimit`]).
pub fn solve_full_on(
    lib: Library,
    spec: &Spec,
    opts: &SolveOptions,
) -> Result<(Solution, Option<Regions>), BddError> {
    solve_layout_on(lib, spec, opts, None, Reordering::default())
}

/// [`solve_regions`] with a given reordering policy (tests force [`Reordering::Always`]
/// to show that no answer depends on the order).
pub fn solve_reordering(
    spec: &Spec,
    opts: &SolveOptions,
    reordering: Reordering,
) -> Result<(Solution, Option<Regions>), BddError> {
    solve_layout_on(Library::Oxidd, spec, opts, None, reordering)
}

/// [`solve_full_on`] with the layout given, or chosen here when `None`.
fn solve_layout_on(
    lib: Library,
    spec: &Spec,
    opts: &SolveOptions,
    layout: Option<Layout>,
    reordering: Reordering,
) -> Result<(Solution, Option<Regions>), BddError> {
    let (n, n_env) = (spec.vocab.len(), spec.vocab.n_env());
    let layout = match layout {
        Some(l) => l,
        None => choose_layout(spec, opts.deadline)?,
    };
    let mut pos = Some(layout.pos.clone());
    let reordering = match std::env::var("TASKREPAIR_REORDER").as_deref() {
        Ok("off") => Reordering::Off,
        Ok("always") => Reordering::Always,
        _ => reordering,
    };
    match lib {
        Library::Biodivine => {
            solve_layout_with(&Biodivine::new(n, n_env, pos)?, spec, opts, layout.joint)
        }
        Library::Oxidd => {
            // One worker: OxiDD's parallel apply gave no clear gain on the families here
            // (measured on a shared 2-core machine), and one thread keeps the
            // comparison with single-threaded Slugs fair.
            let threads = 1;
            let started = Instant::now();
            let mut tried = 0;
            let caps = capacities(n, opts.max_graph_bytes);
            for (k, &cap) in caps.iter().enumerate() {
                check_deadline(opts.deadline, "building the BDDs")?;
                tried = cap;
                let m = match Oxidd::new(n, n_env, pos.clone(), cap, threads) {
                    Err(BddError::OutOfMemory) => continue,
                    other => other?.with_reordering(reordering, opts.deadline),
                };
                let m = if k + 1 < caps.len() { m.growing() } else { m };
                match solve_layout_with(&m, spec, opts, layout.joint) {
                    // The next, larger store starts from the order sifting reached.
                    Err(BddError::OutOfMemory) => {
                        if std::env::var_os("TASKREPAIR_TRACE_SIFT").is_some() {
                            eprintln!(
                                "store of {cap} nodes full after {:?} at {:.3} s",
                                m.reorder_stats(),
                                started.elapsed().as_secs_f64()
                            );
                        }
                        pos = Some(m.current_order())
                    }
                    other => return other,
                }
            }
            Err(BddError::NodeLimit {
                nodes: tried,
                limit_bytes: opts.max_graph_bytes,
            })
        }
    }
}

/// Translates formulas of `arena` into BDDs, sharing the work on common subformulas
/// (the arena is hash-consed and in topological order, so one pass in increasing id
/// order over the nodes the roots reach builds every node after its children).
fn build<M: Manager>(
    m: &M,
    arena: &FormulaArena,
    roots: &[NodeId],
    deadline: Option<Deadline>,
) -> Result<Vec<M::F>, BddError> {
    let mut nodes: Vec<NodeId> = Vec::new();
    for &r in roots {
        nodes.extend(arena.reachable(r));
    }
    nodes.sort_unstable();
    nodes.dedup();
    let mut memo: hashbrown::HashMap<NodeId, M::F> = hashbrown::HashMap::with_capacity(nodes.len());
    for (k, n) in nodes.into_iter().enumerate() {
        if k % 64 == 0 {
            check_deadline(deadline, "building the BDDs")?;
        }
        // Children come earlier in `nodes` (smaller ids), so `memo` has them.
        let f = {
            let get = |c: &NodeId| lookup(&memo, *c);
            match arena.node(n) {
                Node::Const(true) => m.tt(),
                Node::Const(false) => m.ff(),
                Node::Var { var, primed } => m.var(var.index(), *primed)?,
                Node::Not(a) => m.not(get(a)?)?,
                Node::And(cs) => {
                    let mut acc = m.tt();
                    for c in cs.iter() {
                        acc = m.and(&acc, get(c)?)?;
                    }
                    acc
                }
                Node::Or(cs) => {
                    let mut acc = m.ff();
                    for c in cs.iter() {
                        acc = m.or(&acc, get(c)?)?;
                    }
                    acc
                }
                Node::Xor(a, b) => m.xor(get(a)?, get(b)?)?,
                Node::Iff(a, b) => m.iff(get(a)?, get(b)?)?,
                Node::Implies(a, b) => m.implies(get(a)?, get(b)?)?,
            }
        };
        memo.insert(n, f);
    }
    roots.iter().map(|r| lookup(&memo, *r).cloned()).collect()
}

/// The BDD built for node `c`; missing only if the arena were not topologically
/// ordered, which `FormulaArena` guarantees (children are interned first).
fn lookup<F>(memo: &hashbrown::HashMap<NodeId, F>, c: NodeId) -> Result<&F, BddError> {
    memo.get(&c)
        .ok_or_else(|| BddError::Unsupported("formula arena not topologically ordered".into()))
}

/// The conjunction of some BDDs.
fn conj<M: Manager>(m: &M, fs: &[M::F], deadline: Option<Deadline>) -> Result<M::F, BddError> {
    let mut acc = m.tt();
    for f in fs {
        check_deadline(deadline, "building the BDDs")?;
        acc = m.and(&acc, f)?;
    }
    Ok(acc)
}

/// Whether `f` mentions a variable of `player` in copy `primed`.
fn mentions(spec: &Spec, f: NodeId, player: Player, primed: bool) -> bool {
    spec.arena
        .support(f)
        .iter()
        .any(|(v, p)| *p == primed && spec.vocab.player(*v) == player)
}

/// The game as BDDs.
pub struct Game<M: Manager> {
    /// ρe.
    pub env_safety: M::F,
    /// ρs.
    pub sys_safety: M::F,
    /// Whether ρe mentions y' (then `cox` uses Slugs' general form).
    pub env_reads_next_sys: bool,
    /// The assumptions Je_i (transition formulas).
    pub assumptions: Vec<M::F>,
    /// What the system's reply is conjoined with in the split cox: ρs, or ρe ∧ ρs
    /// after [`Game::join_env_safety`].
    pub moves: M::F,
    /// `moves ∧ ¬Je_i` for every assumption, for the split controllable predecessor.
    pub sys_safety_not_assumption: Vec<M::F>,
    /// The guarantees Js_j (transition formulas).
    pub guarantees: Vec<M::F>,
    /// The conjuncts of θe over environment variables only.
    pub env_init: M::F,
    /// θs together with the conjuncts of θe that mention system variables (split as
    /// the explicit solver splits them).
    pub sys_init: M::F,
    /// When to give up (looked at between BDD operations of the fixpoint).
    pub deadline: Option<Deadline>,
}

impl<M: Manager> Game<M> {
    /// Translates the spec.
    pub fn new(m: &M, spec: &Spec) -> Result<Game<M>, BddError> {
        Game::new_until(m, spec, None)
    }

    /// Translates the spec, stopping with [`BddError::TimeLimit`] once `deadline`
    /// passes (here and in every fixpoint run on this game).
    pub fn new_until(m: &M, spec: &Spec, deadline: Option<Deadline>) -> Result<Game<M>, BddError> {
        let env_safety = spec.env_safety();
        let sys_safety = spec.sys_safety();
        let env_reads_next_sys = env_safety
            .iter()
            .any(|&f| mentions(spec, f, Player::Sys, true));
        let mut env_init = Vec::new();
        let mut sys_init = spec.formulas(Section::SysInit);
        for f in spec.formulas(Section::EnvInit) {
            if mentions(spec, f, Player::Sys, false) {
                sys_init.push(f);
            } else {
                env_init.push(f);
            }
        }
        let a = spec.assumptions();
        let g = spec.guarantees();
        // One translation pass for everything, so shared subformulas are built once.
        let mut roots = Vec::new();
        roots.extend(&env_safety);
        roots.extend(&sys_safety);
        roots.extend(&a);
        roots.extend(&g);
        roots.extend(&env_init);
        roots.extend(&sys_init);
        let all = build(m, &spec.arena, &roots, deadline)?;
        let mut it = all.into_iter();
        let mut take = |k: usize| -> Vec<M::F> { it.by_ref().take(k).collect() };
        let es = take(env_safety.len());
        let ss = take(sys_safety.len());
        let assumptions = take(a.len());
        let guarantees = take(g.len());
        let ei = take(env_init.len());
        let si = take(sys_init.len());
        let sys_safety = conj(m, &ss, deadline)?;
        let env_safety = conj(m, &es, deadline)?;
        let moves = sys_safety.clone();
        let sys_safety_not_assumption = assumptions
            .iter()
            .map(|je| {
                let n = m.not(je)?;
                m.and(&moves, &n)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Game {
            env_safety,
            moves,
            sys_safety,
            env_reads_next_sys,
            assumptions,
            sys_safety_not_assumption,
            guarantees,
            env_init: conj(m, &ei, deadline)?,
            sys_init: conj(m, &si, deadline)?,
            deadline,
        })
    }

    /// Whether ρe ∧ ρs has at most [`JOINT_FACTOR`] times the nodes of ρs (and ρe does
    /// not read y'): then [`Game::join_env_safety`] pays.
    pub fn joint_is_small(&self, m: &M) -> Result<bool, BddError> {
        if self.env_reads_next_sys {
            return Ok(false);
        }
        let joint = m.and(&self.env_safety, &self.sys_safety)?;
        Ok(m.nodes(&joint) <= JOINT_FACTOR * m.nodes(&self.sys_safety).max(1))
    }

    /// Conjoins ρe into the system's side of the split cox: `∃y'. (ρe ∧ ρs ∧ T)`
    /// instead of `∃y'. (ρs ∧ T)`. The same cox (the outer `∃x'. ρe ∧ ¬…` only looks
    /// where ρe holds, and ρe does not read y'), but the intermediate over (x, y, x')
    /// no longer describes replies to environment moves ρe forbids (on
    /// cinderella_n6_k2_c13_b6 its largest value shrinks fivefold). When ρe ∧ ρs is
    /// much larger than ρs (factory: 46 k against 132 nodes) it costs more than it
    /// saves, hence [`Game::joint_is_small`].
    pub fn join_env_safety(&mut self, m: &M) -> Result<(), BddError> {
        if self.env_reads_next_sys {
            return Ok(());
        }
        self.moves = m.and(&self.env_safety, &self.sys_safety)?;
        self.sys_safety_not_assumption = self
            .assumptions
            .iter()
            .map(|je| {
                let n = m.not(je)?;
                m.and(&self.moves, &n)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(())
    }

    /// [`BddError::TimeLimit`] in `phase` if the deadline has passed.
    pub fn check(&self, phase: &'static str) -> Result<(), BddError> {
        check_deadline(self.deadline, phase)
    }

    /// The controllable predecessor of a transition set `t`: the states from which for
    /// every environment move allowed by ρe the system has a reply allowed by ρs with
    /// the transition in `t`; Slugs' `∀x'. ∃y'. (ρe → ρs ∧ t)`.
    pub fn cox(&self, m: &M, t: &M::F) -> Result<M::F, BddError> {
        if self.env_reads_next_sys {
            let st = m.and(&self.sys_safety, t)?;
            let imp = m.implies(&self.env_safety, &st)?;
            let e = m.exists(&imp, Quant::NextSys)?;
            m.forall(&e, Quant::NextEnv)
        } else {
            // With ρe free of y' this is ¬∃x'. ρe ∧ ¬∃y'. (ρs ∧ t): two relational
            // products, never the full implication.
            let e = m.and_exists(&self.sys_safety, t, Quant::NextSys)?;
            let ne = m.not(&e)?;
            let bad = m.and_exists(&self.env_safety, &ne, Quant::NextEnv)?;
            m.not(&bad)
        }
    }

    /// `cox` given `e = ∃y'. (ρs ∧ t)` already computed: `¬∃x'. (ρe ∧ ¬e)`. Only valid
    /// when ρe does not read y'.
    fn cox_of_reply(&self, m: &M, e: &M::F) -> Result<M::F, BddError> {
        let ne = m.not(e)?;
        let bad = m.and_exists(&self.env_safety, &ne, Quant::NextEnv)?;
        m.not(&bad)
    }

    /// Whether the initial states the semantics demands are all in `z` (a superset of
    /// the winning region gives an upper bound: false means unrealizable).
    pub fn init_ok(&self, m: &M, z: &M::F, sem: InitSemantics) -> Result<bool, BddError> {
        match sem {
            InitSemantics::Slugs => {
                // ∀x. θe(x) → ∃y. θs(x, y) ∧ z(x, y)
                let good = m.and_exists(&self.sys_init, z, Quant::CurSys)?;
                let ng = m.not(&good)?;
                let bad = m.and(&self.env_init, &ng)?;
                Ok(m.is_false(&bad))
            }
            InitSemantics::Robotics => {
                // ∀x, y. θe ∧ θs → z
                let init = m.and(&self.env_init, &self.sys_init)?;
                let nz = m.not(z)?;
                let bad = m.and(&init, &nz)?;
                Ok(m.is_false(&bad))
            }
        }
    }
}

/// The text of [`BddError::NodeLimit`].
fn node_limit_message(nodes: usize, limit_bytes: usize) -> String {
    if nodes == 0 {
        format!(
            "memory limit reached: --max-memory {} MiB is too small for a BDD node store",
            limit_bytes >> 20
        )
    } else {
        format!(
            "memory limit reached: the BDD node store of {nodes} nodes (about {} MiB) is full and --max-memory {} MiB allows no larger one",
            (nodes * BYTES_PER_NODE) >> 20,
            limit_bytes >> 20
        )
    }
}

/// The phase named in a time-limit error of the fixpoint.
const SOLVING: &str = "solving the game with BDDs";

/// What the fixpoint found.
pub struct Fixpoint<M: Manager> {
    /// The winning region (or, when stopped early, a superset that already misses
    /// a required initial state).
    pub z: M::F,
    /// Whether the outer fixpoint was stopped early because `z` missed the initial
    /// states.
    pub stopped_early: bool,
    /// Outer iterations done.
    pub iterations: usize,
}

/// Slugs' transition-based GR(1) fixpoint. With `early`, stops as soon as the outer
/// iterate (which only shrinks) misses an initial state the semantics demands.
pub fn winning<M: Manager>(
    m: &M,
    g: &Game<M>,
    early: Option<InitSemantics>,
) -> Result<Fixpoint<M>, BddError> {
    let mut z = m.tt();
    let mut iterations = 0;
    // Fixpoint recycling: the X of goal j, ring r, assumption i from the previous
    // outer iteration, `prev[j][r][i]`. Z only shrinks, so (by monotonicity, ring by
    // ring) each X of this iteration lies inside the previous one, and the previous
    // one is a post-fixpoint of this iteration's operator; starting νX there instead
    // of at true reaches the same greatest fixpoint in fewer steps. Rings past the
    // previous iteration's last one start at its last ring's X, computed at its
    // converged Y, which bounds every ring.
    let mut prev: Vec<Vec<Vec<M::F>>> = vec![Vec::new(); g.guarantees.len()];
    loop {
        iterations += 1;
        let z_next = m.to_next(&z)?;
        let mut new_z = m.tt();
        for (j, js) in g.guarantees.iter().enumerate() {
            let GoalFixpoint { y, rings } = mu_y(m, g, js, &z_next, &prev[j])?;
            prev[j] = rings;
            new_z = m.and(&new_z, &y)?;
            if let Some(sem) = early {
                // new_z only shrinks with further goals and iterations.
                if !g.init_ok(m, &new_z, sem)? {
                    return Ok(Fixpoint {
                        z: new_z,
                        stopped_early: true,
                        iterations,
                    });
                }
            }
        }
        if m.same(&new_z, &z) {
            return Ok(Fixpoint {
                z,
                stopped_early: false,
                iterations,
            });
        }
        z = new_z;
    }
}

/// One goal's least fixpoint Y and the Xs of its rings, `rings[r][i]` for ring `r`
/// and assumption `i`.
struct GoalFixpoint<F> {
    y: F,
    rings: Vec<Vec<F>>,
}

/// One goal's `μY. ∪_i νX. cox((Js ∧ Z') ∨ Y' ∨ (¬Je_i ∧ X'))`: the converged Y and
/// its rings' Xs (`rings[r][i]`), each νX started from the previous outer
/// iteration's ring `prev[r]` (or its last ring past its end; true without one).
fn mu_y<M: Manager>(
    m: &M,
    g: &Game<M>,
    js: &M::F,
    z_next: &M::F,
    prev: &[Vec<M::F>],
) -> Result<GoalFixpoint<M::F>, BddError> {
    let mut live = m.and(js, z_next)?;
    let mut y = m.ff();
    let mut rings: Vec<Vec<M::F>> = Vec::new();
    loop {
        g.check(SOLVING)?;
        let y_next = m.to_next(&y)?;
        let grown = m.or(&live, &y_next)?;
        // An unchanged `live` gives this ring the operators of the last one, whose
        // greatest fixpoints are already in y: y has converged.
        if !rings.is_empty() && m.same(&grown, &live) {
            return Ok(GoalFixpoint { y, rings });
        }
        live = grown;
        // ∃y'. ρs ∧ (live ∨ (X' ∧ ¬Je_i)) splits into a part fixed for this ring,
        // ∃y'. ρs ∧ live, and ∃y'. (ρs ∧ ¬Je_i) ∧ X': the inner loop only recomputes
        // the second (the same sets as Slugs' single product).
        let reach_live = if g.env_reads_next_sys {
            None
        } else {
            Some(m.and_exists(&g.moves, &live, Quant::NextSys)?)
        };
        let start = prev.get(rings.len()).or(prev.last());
        let mut good = y.clone();
        let mut ring = Vec::with_capacity(g.assumptions.len());
        for (i, (je, sys_not_je)) in g
            .assumptions
            .iter()
            .zip(&g.sys_safety_not_assumption)
            .enumerate()
        {
            let from = start.map_or_else(|| m.tt(), |s| s[i].clone());
            let x = nu_x(m, g, &live, reach_live.as_ref(), je, sys_not_je, from)?;
            good = m.or(&good, &x)?;
            ring.push(x);
        }
        rings.push(ring);
        if m.same(&good, &y) {
            return Ok(GoalFixpoint { y, rings });
        }
        y = good;
    }
}

/// One assumption's `νX. cox(live ∨ (X' ∧ ¬Je))`, iterated from `from` (true, or the
/// previous outer iteration's X: a post-fixpoint of this operator). With `reach_live`
/// (`∃y'. ρs ∧ live`, given when ρe does not read y') only `∃y'. (ρs ∧ ¬Je) ∧ X'`
/// is recomputed per step.
fn nu_x<M: Manager>(
    m: &M,
    g: &Game<M>,
    live: &M::F,
    reach_live: Option<&M::F>,
    je: &M::F,
    sys_not_je: &M::F,
    from: M::F,
) -> Result<M::F, BddError> {
    // With Je true the operator ignores X: its one value is the fixpoint.
    let constant = m.same(je, &m.tt());
    let mut x = from;
    loop {
        g.check(SOLVING)?;
        let x_next = m.to_next(&x)?;
        let nx = match reach_live {
            Some(a) => {
                let b = m.and_exists(sys_not_je, &x_next, Quant::NextSys)?;
                let e = m.or(a, &b)?;
                g.cox_of_reply(m, &e)?
            }
            None => {
                let not_je = m.not(je)?;
                let stay = m.and(&x_next, &not_je)?;
                let t = m.or(live, &stay)?;
                g.cox(m, &t)?
            }
        };
        if constant || m.same(&nx, &x) {
            return Ok(nx);
        }
        x = nx;
    }
}

/// [`solve`] on a given manager.
pub fn solve_with<M: Manager>(
    m: &M,
    spec: &Spec,
    opts: &SolveOptions,
) -> Result<Solution, BddError> {
    solve_layout_with(m, spec, opts, None).map(|(s, _)| s)
}

/// [`solve_regions`] on a given manager; with `joint`, the system's side of the split
/// cox also carries ρe (see [`Game::join_env_safety`]) when that keeps it small.
pub fn solve_layout_with<M: Manager>(
    m: &M,
    spec: &Spec,
    opts: &SolveOptions,
    joint: Option<bool>,
) -> Result<(Solution, Option<Regions>), BddError> {
    let start = Instant::now();
    let mut g = Game::new_until(m, spec, opts.deadline)?;
    let join = match joint {
        Some(j) => j,
        None => g.joint_is_small(m)?,
    };
    if join {
        g.join_env_safety(m)?;
    }
    let build_seconds = start.elapsed().as_secs_f64();
    let t = Instant::now();
    // The early stop only shortens unrealizable runs; a strategy needs the exact region.
    let early =
        (!opts.counter_strategy && !opts.strategy && !opts.regions).then_some(opts.semantics);
    let fp = winning(m, &g, early)?;
    let realizable = !fp.stopped_early && g.init_ok(m, &fp.z, opts.semantics)?;
    let strategy = if realizable && opts.strategy {
        let names: Vec<String> = spec.vocab.iter().map(|(_, v)| v.name.clone()).collect();
        Some(extract::strategy(m, &g, &fp.z, &names, spec.vocab.n_env())?)
    } else {
        None
    };
    let n = spec.vocab.len() as i32;
    let all_states = 2f64.powi(n);
    let winning_all = m.count_states(&fp.z);
    let regions = if opts.regions {
        // The fixpoint ran to the end (no early stop), so z is the exact region.
        let reach = reachable(m, &g)?;
        let states = m.count_states(&reach);
        let sys_winning = m.count_states(&m.and(&reach, &fp.z)?);
        Some(Regions {
            counted_over: "reachable states",
            states,
            sys_winning,
            env_winning: states - sys_winning,
            all_states,
            env_winning_all: all_states - winning_all,
        })
    } else {
        None
    };
    let counter_strategy = if opts.counter_strategy && !realizable {
        Some(counter::counter_strategy(m, &g, &fp.z, spec, opts)?)
    } else {
        None
    };
    let stats = SolveStats {
        states: all_states as usize,
        choice_nodes: 0,
        edges: 0,
        winning_states: winning_all as usize,
        // No explicit graph is built.
        graph_bytes: 0,
        build_seconds,
        solve_seconds: t.elapsed().as_secs_f64(),
    };
    Ok((
        Solution {
            realizable,
            stats,
            strategy,
            counter_strategy,
        },
        regions,
    ))
}

#[cfg(test)]
mod tests;
