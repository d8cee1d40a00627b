//! A repair suggestion, its independent verification, and the model with it applied.
//!
//! Verification shares nothing with the search: the model with the suggested skills
//! added is encoded from scratch, solved by [`crate::game::solve`] on its own game (not
//! the repair game's sub-game), and the strategy it returns is checked by
//! [`crate::check::check_strategy`] against the encoded spec. Only a suggestion that
//! passes is reported.

use super::RepairError;
use crate::check::check_strategy;
use crate::game::{solve, SolveOptions};
use crate::skills::encode::encode_with_predicates;
use crate::skills::{Predicate, Skill, SkillModel};
use serde::{Deserialize, Serialize};

/// One suggestion: new skills that make the task realizable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Suggestion {
    /// 1-based, in the order suggestions were found (`--apply K` takes this number).
    pub index: usize,
    /// The method that found it: `sat` or `enumerate`.
    pub method: String,
    /// The new skills, as `skills.json` writes skills.
    pub skills: Vec<Skill>,
    /// The candidates they are (indices into the candidate list of the run).
    pub candidates: Vec<usize>,
    /// Each new skill in words: symbol names, or the task's predicates where they
    /// describe it.
    pub words: Vec<String>,
    /// What the verification solved and checked.
    pub verified: Verification,
    /// Seconds from the start of the run until it was verified.
    pub seconds: f64,
}

/// What verifying a suggestion solved and checked.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verification {
    /// States of the repaired task's game.
    pub states: usize,
    /// Nodes of the strategy found for it.
    pub strategy_nodes: usize,
    /// Strategy edges the checker followed.
    pub checked_edges: usize,
}

/// `model` with `skills` added: a valid skill model (`skills.json`), or the reason it is
/// not one.
pub fn apply(model: &SkillModel, skills: &[Skill]) -> Result<SkillModel, RepairError> {
    let mut m = model.clone();
    m.skills.extend(skills.iter().cloned());
    m.validate().map_err(|e| RepairError::Encode(e.into()))?;
    Ok(m)
}

/// Encodes the model with `skills` added and the task, solves it from scratch and checks
/// the strategy; an error unless the repaired task is realizable and the strategy
/// passes the check.
pub fn verify(
    model: &SkillModel,
    skills: &[Skill],
    predicates: &[Predicate],
    task: &str,
    file: &str,
    opts: &SolveOptions,
) -> Result<Verification, RepairError> {
    let repaired = apply(model, skills)?;
    let spec = encode_with_predicates(&repaired, predicates, task, file)?;
    let solved = solve(
        &spec,
        &SolveOptions {
            strategy: true,
            counter_strategy: false,
            ..opts.clone()
        },
    )?;
    let names: Vec<&str> = skills.iter().map(|s| s.name.as_str()).collect();
    let Some(strategy) = solved.strategy.filter(|_| solved.realizable) else {
        return Err(RepairError::Unverified(format!(
            "with {} the task is still unrealizable when solved from scratch",
            names.join(", ")
        )));
    };
    let report = check_strategy(&spec, &strategy, opts.semantics).map_err(|e| {
        RepairError::Unverified(format!(
            "the strategy for the task with {} fails the check: {e}",
            names.join(", ")
        ))
    })?;
    Ok(Verification {
        states: solved.stats.states,
        strategy_nodes: strategy.nodes.len(),
        checked_edges: report.edges,
    })
}
