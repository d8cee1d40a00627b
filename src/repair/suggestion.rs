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
    /// Precondition combinations added to existing skills (synthesis only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub preconditions_added: Vec<PreconditionAdded>,
    /// Outcomes removed from existing skills (synthesis only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outcomes_removed: Vec<OutcomesRemoved>,
    /// For a plain spec (synthesis only): the changed skill transitions as spec lines,
    /// `skill & pre -> ((post') | ...)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spec_lines: Vec<String>,
    /// For a plain spec: the repaired spec (`.structuredslugs` text), for `--apply`.
    #[serde(skip)]
    pub repaired_spec: Option<String>,
    /// What the verification solved and checked.
    pub verified: Verification,
    /// Seconds from the start of the run until it was verified.
    pub seconds: f64,
}

/// Precondition combinations added to one skill (a skill variable of the spec: a
/// skill, or one partition `<skill>_<k>` of a split skill).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PreconditionAdded {
    /// The skill variable.
    pub skill: String,
    /// The combinations added to its precondition.
    pub combinations: Vec<Vec<String>>,
}

/// Outcomes removed from one skill variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutcomesRemoved {
    /// The skill variable.
    pub skill: String,
    /// The outcomes removed.
    pub outcomes: Vec<crate::skills::Outcome>,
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
    apply_changes(model, skills, &[], &[])
}

/// `model` with `skills` added, precondition combinations `added` and outcomes
/// `removed` applied: a valid skill model, or the reason it is not one.
pub fn apply_changes(
    model: &SkillModel,
    skills: &[Skill],
    added: &[PreconditionAdded],
    removed: &[OutcomesRemoved],
) -> Result<SkillModel, RepairError> {
    let mut m = model.clone();
    let vars = model.skill_vars();
    let find = |name: &str| {
        vars.iter().find(|v| v.name == name).ok_or_else(|| {
            RepairError::Unverified(format!("the suggestion names no skill `{name}`"))
        })
    };
    for a in added {
        let v = find(&a.skill)?;
        let part = &mut m.skills[v.skill].partitions[v.partition];
        for c in &a.combinations {
            if !part.precondition.contains(c) {
                part.precondition.push(c.clone());
            }
        }
    }
    for r in removed {
        let v = find(&r.skill)?;
        let part = &mut m.skills[v.skill].partitions[v.partition];
        part.outcomes.retain(|o| !r.outcomes.contains(o));
    }
    m.skills.extend(skills.iter().cloned());
    m.validate().map_err(|e| RepairError::Encode(e.into()))?;
    Ok(m)
}

impl Suggestion {
    /// The model with this suggestion applied.
    pub fn apply_to(&self, model: &SkillModel) -> Result<SkillModel, RepairError> {
        apply_changes(
            model,
            &self.skills,
            &self.preconditions_added,
            &self.outcomes_removed,
        )
    }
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
    let names: Vec<&str> = skills.iter().map(|s| s.name.as_str()).collect();
    verify_model(&repaired, predicates, task, file, opts, &names.join(", "))
}

/// Encodes the repaired model `repaired` with the task, solves it from scratch and
/// checks the strategy (`what` names the change in errors).
pub fn verify_model(
    repaired: &SkillModel,
    predicates: &[Predicate],
    task: &str,
    file: &str,
    opts: &SolveOptions,
    what: &str,
) -> Result<Verification, RepairError> {
    let spec = encode_with_predicates(repaired, predicates, task, file)?;
    verify_spec(&spec, opts, what)
}

/// Solves `spec` from scratch and checks the strategy: an error unless it is
/// realizable and the strategy passes the check (`what` names the change in errors).
pub fn verify_spec(
    spec: &crate::spec::Spec,
    opts: &SolveOptions,
    what: &str,
) -> Result<Verification, RepairError> {
    let solved = solve(
        spec,
        &SolveOptions {
            strategy: true,
            counter_strategy: false,
            ..opts.clone()
        },
    )?;
    let Some(strategy) = solved.strategy.filter(|_| solved.realizable) else {
        return Err(RepairError::Unverified(format!(
            "with {what} the task is still unrealizable when solved from scratch"
        )));
    };
    let report = check_strategy(spec, &strategy, opts.semantics).map_err(|e| {
        RepairError::Unverified(format!(
            "the strategy for the task with {what} fails the check: {e}"
        ))
    })?;
    Ok(Verification {
        states: solved.stats.states,
        strategy_nodes: strategy.nodes.len(),
        checked_edges: report.edges,
    })
}
