//! What `demo` found, as `summary.json` holds it: the figures `report` turns into the
//! paper's tables, and the files written beside it (paths relative to the out folder).

use serde::{Deserialize, Serialize};

/// The whole demo.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct DemoSummary {
    /// The domains, in the order they ran.
    pub domains: Vec<DomainResult>,
    /// Wall-clock seconds of the whole demo.
    pub seconds: f64,
    /// Cores the machine has (`std::thread::available_parallelism`).
    pub cores: usize,
    /// The one-minute load average when the demo ended (Linux), if known.
    pub load: Option<f64>,
    /// The options it ran with, as a command line.
    pub command: String,
}

/// One domain: its learned model and its tasks.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct DomainResult {
    /// `blocks`, `plates` or `vials`.
    pub domain: String,
    /// Table 1's figures of the model learned from the bundled transitions.
    pub learn: LearnFigures,
    /// The learned model (`skills.json`).
    pub model: String,
    /// The learned symbols drawn (paper Figure 4), when drawn.
    pub symbols_png: Option<String>,
    /// The base task and the unrealizable variants.
    pub tasks: Vec<TaskResult>,
}

/// The paper's Table 1 for one learned model.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct LearnFigures {
    /// Skills given (columns of the oracle).
    pub given_skills: usize,
    /// Skill partitions learned.
    pub partitions: usize,
    /// Symbols.
    pub symbols: usize,
    /// Factors.
    pub factors: usize,
    /// Formulas of φ_skills (preconditions, effects, frame axioms, mutual exclusions).
    pub formulas: usize,
    /// Transitions learned from.
    pub transitions: usize,
    /// Seconds the learner took (reading the data not counted).
    pub seconds: f64,
}

/// One task on the learned model.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TaskResult {
    /// `base`, `unreal1`, …
    pub task: String,
    /// The model the task is posed over, in words (`learned`, `learned without c_to_b`).
    pub model: String,
    /// Whether the learned model and the task are realizable.
    pub realizable: bool,
    /// Whether the domain's ground truth says it should be.
    pub expected_realizable: bool,
    /// The encoded spec (`.structuredslugs`).
    pub spec: String,
    /// The strategy (JSON), when realizable.
    pub strategy: Option<String>,
    /// The strategy in closed loop, when realizable.
    pub simulation: Option<SimFigures>,
    /// The explanation, when unrealizable.
    pub explanation: Option<ExplainFigures>,
    /// One repair run per method, when unrealizable.
    pub repairs: Vec<MethodResult>,
    /// The suggestion applied and the repaired task in closed loop.
    pub applied: Option<Applied>,
}

/// A closed-loop simulation's totals.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SimFigures {
    /// Runs done.
    pub runs: usize,
    /// Steps per run.
    pub steps: usize,
    /// Liveness goals of the task.
    pub goals: usize,
    /// Runs that reached every goal.
    pub runs_all_goals: usize,
    /// Safety violations over all runs.
    pub safety_violations: usize,
    /// Sensing steps where a factor matched no symbol.
    pub no_symbol_steps: usize,
    /// Sensing steps where a factor matched several symbols.
    pub ambiguous_steps: usize,
    /// Skills refused (by the oracle, or a scripted skill outside its precondition).
    pub refused_skills: usize,
    /// Steps a suggested (scripted) skill moved the objects.
    pub scripted_moves: usize,
    /// Steps a suggested skill's outcome could not be reached.
    pub unreachable_moves: usize,
    /// Strategy nodes.
    pub strategy_nodes: usize,
    /// The first run drawn.
    pub png: Option<String>,
    /// Seconds (synthesis and simulation).
    pub seconds: f64,
}

/// An explanation's figures.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ExplainFigures {
    /// Lines of the task in the minimal unrealizable core.
    pub core_lines: usize,
    /// The explanation in words.
    pub text: String,
    /// The same as JSON.
    pub json: String,
    /// Seconds.
    pub seconds: f64,
}

/// One repair run.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct MethodResult {
    /// `sat`, `enumerate` or `synthesis`.
    pub method: String,
    /// At most this many new skills per suggestion.
    pub max_new: usize,
    /// Suggestions found.
    pub suggestions: usize,
    /// Minimal repairs (`sat`), when known.
    pub minimal_repairs: Option<usize>,
    /// Algorithm 1's working combinations (the paper's enumeration count), when known.
    pub working_combinations: Option<u64>,
    /// Candidate skills (the search methods).
    pub candidates: usize,
    /// Games solved in the search.
    pub game_solves: u64,
    /// Seconds of the search.
    pub seconds: f64,
    /// Whether the search finished.
    pub complete: bool,
    /// Why it stopped when it did not.
    pub stopped: Option<String>,
    /// Suggestions verified by the demo (encoded from scratch, solved, checked), of
    /// those it tried to verify.
    pub verified: usize,
    /// Suggestions it tried to verify.
    pub verify_tried: usize,
    /// The suggestions (JSON lines, the first ones) and the summary line.
    pub jsonl: String,
}

/// The suggestion applied to the task's model.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Applied {
    /// The method that found it.
    pub method: String,
    /// Its index in that run (1-based).
    pub index: usize,
    /// What it adds or changes, in words.
    pub words: Vec<String>,
    /// The repaired model (`skills.json`).
    pub model: String,
    /// The repaired spec.
    pub spec: String,
    /// The repaired task in closed loop (suggested skills run as scripted moves).
    pub simulation: Option<SimFigures>,
    /// Suggestions simulated before this one was kept (their runs missed a goal).
    pub simulated_before: usize,
    /// The suggestion drawn over the model's symbols (`<task>.repair.png`: where each
    /// new skill takes an object from and to), when it could be drawn.
    #[serde(default)]
    pub png: Option<String>,
}
