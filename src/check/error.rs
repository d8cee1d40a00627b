//! What a check can find wrong. Every variant names the node (an index into the
//! strategy's `nodes`) and renders the valuations involved as `name=value` lists.

/// A reason why a strategy or counter-strategy does not witness what it claims.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CheckError {
    /// The strategy's variable list differs from the spec's vocabulary (names or order).
    #[error("variables do not match the spec: {detail}")]
    VariableMismatch {
        /// The first difference found.
        detail: String,
    },
    /// A counter-strategy's `n_env` differs from the spec's number of environment variables.
    #[error("counter-strategy declares {found} environment variables, the spec has {expected}")]
    EnvCountMismatch {
        /// Environment variables in the spec.
        expected: usize,
        /// `n_env` of the counter-strategy.
        found: usize,
    },
    /// The spec uses a feature the checker does not handle (e.g. primed variables in an
    /// initial condition, primed system variables in the environment's safety).
    #[error("cannot check against this spec: {0}")]
    Unsupported(String),
    /// A node whose data is not well formed (state length, values other than 0/1,
    /// successor indices out of range, dead-end fields).
    #[error("node {node} is malformed: {reason}")]
    MalformedNode {
        /// The node.
        node: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// An entry of `initial` that is not a node index.
    #[error("initial node index {index} is out of range ({nodes} nodes)")]
    BadInitialIndex {
        /// The offending index.
        index: usize,
        /// How many nodes there are.
        nodes: usize,
    },
    /// An initial node whose state violates an initial condition.
    #[error("initial node {node} ({state}) violates {condition}")]
    InitialViolation {
        /// The node.
        node: usize,
        /// Its valuation.
        state: String,
        /// Which condition and conjunct failed, e.g. `ENV_INIT conjunct 0`.
        condition: String,
    },
    /// A strategy lacks an initial node the semantics demands.
    #[error("no initial node for {state} ({semantics} semantics)")]
    MissingInitial {
        /// The uncovered environment valuation (Slugs) or full valuation (robotics).
        state: String,
        /// `"Slugs"` or `"robotics"`.
        semantics: &'static str,
    },
    /// A counter-strategy's initial nodes do not show that the initial condition fails.
    #[error("the initial nodes do not witness unrealizability ({semantics} semantics): {reason}")]
    NoInitialWitness {
        /// `"Slugs"` or `"robotics"`.
        semantics: &'static str,
        /// Why not.
        reason: String,
    },
    /// An environment move (a strategy successor's inputs, or a counter-strategy node's
    /// `env_move`) that the environment's safety forbids.
    #[error("node {node} ({state}): environment move to {env_move}{} violates ENV_TRANS conjunct {conjunct}",
        succ.map(|s| format!(" (successor {s})")).unwrap_or_default())]
    EnvSafetyViolation {
        /// The node moved from.
        node: usize,
        /// The successor carrying the move, for strategies.
        succ: Option<usize>,
        /// The node's valuation.
        state: String,
        /// The environment's next values.
        env_move: String,
        /// Index of the first failing conjunct of `Spec::env_safety()`.
        conjunct: usize,
    },
    /// A transition to a successor that the system's safety forbids.
    #[error("edge {node} -> {succ} ({state} -> {next}) violates SYS_TRANS conjunct {conjunct}")]
    SysSafetyViolation {
        /// The node moved from.
        node: usize,
        /// The successor.
        succ: usize,
        /// The node's valuation.
        state: String,
        /// The successor's valuation.
        next: String,
        /// Index of the first failing conjunct of `Spec::sys_safety()`.
        conjunct: usize,
    },
    /// A strategy node with no successor for an environment move that is allowed there.
    #[error("node {node} ({state}) has no successor for the allowed environment move {env_move}")]
    MissingEnvMove {
        /// The node.
        node: usize,
        /// Its valuation.
        state: String,
        /// The uncovered environment move.
        env_move: String,
    },
    /// A counter-strategy node with no successor for a legal system reply.
    #[error("node {node} ({state}): after environment move {env_move} the legal system reply {reply} has no successor")]
    MissingSysReply {
        /// The node.
        node: usize,
        /// Its valuation.
        state: String,
        /// Its environment move.
        env_move: String,
        /// The uncovered system reply.
        reply: String,
    },
    /// A counter-strategy successor whose inputs are not the node's `env_move`.
    #[error("node {node} ({state}): successor {succ} carries environment values {found}, not the move {expected}")]
    WrongSuccessorEnv {
        /// The node.
        node: usize,
        /// Its valuation.
        state: String,
        /// The successor.
        succ: usize,
        /// The node's environment move.
        expected: String,
        /// The successor's environment values.
        found: String,
    },
    /// A dead end that is not one: the system does have a legal reply, the dead end holds
    /// other inputs than the move, or a move without replies does not lead to a dead end.
    #[error("node {node} ({state}): {reason}")]
    BadDeadEnd {
        /// The node whose move leads (or should lead) to the dead end.
        node: usize,
        /// Its valuation.
        state: String,
        /// What is wrong.
        reason: String,
    },
    /// A reachable non-dead-end counter-strategy node without an environment move.
    #[error("node {node} ({state}) has no environment move; a counter-strategy must move from every non-dead-end node")]
    EnvMoveAbsent {
        /// The node.
        node: usize,
        /// Its valuation.
        state: String,
    },
    /// A reachable cycle of the strategy on which every assumption holds on some edge but
    /// the guarantee holds on none: a play the system loses.
    #[error("reachable cycle through node {node} ({state}) satisfies every assumption but never guarantee {guarantee}")]
    LosingCycle {
        /// A node on the cycle.
        node: usize,
        /// Its valuation.
        state: String,
        /// Index of the guarantee never reached (in `Spec::guarantees()`).
        guarantee: usize,
    },
    /// A reachable cycle of the counter-strategy on which the system wins.
    #[error("reachable cycle through node {node} ({state}) is won by the system: {reason}")]
    SystemWinningCycle {
        /// A node on the cycle.
        node: usize,
        /// Its valuation.
        state: String,
        /// Which assumption is avoided, or that every guarantee holds.
        reason: String,
    },
}
