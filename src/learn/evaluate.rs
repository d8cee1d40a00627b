//! Measuring a learned model's preconditions against an oracle: per given skill, the
//! precision and recall of "some partition's σ_pre combination holds in the sensed
//! state" against "the oracle allowed the skill". The issue's target is ≥ 0.99 on fresh
//! states; on the training rows it is a quick self-check.

use super::LearnError;
use crate::skills::SkillModel;

/// Agreement of one skill's learned precondition with the oracle.
#[derive(Clone, Debug, PartialEq)]
pub struct Agreement {
    /// The skill's name as given.
    pub skill: String,
    /// States where both allow it.
    pub true_positives: usize,
    /// States where only the model allows it.
    pub false_positives: usize,
    /// States where only the oracle allows it.
    pub false_negatives: usize,
}

impl std::fmt::Display for Agreement {
    /// `skill: precision P recall R (TP tp, FP fp, FN fn)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: precision {:.4} recall {:.4} ({} tp, {} fp, {} fn)",
            self.skill,
            self.precision(),
            self.recall(),
            self.true_positives,
            self.false_positives,
            self.false_negatives
        )
    }
}

impl Agreement {
    /// TP / (TP + FP), 1 when the model never allows the skill.
    pub fn precision(&self) -> f64 {
        let d = self.true_positives + self.false_positives;
        if d == 0 {
            1.0
        } else {
            self.true_positives as f64 / d as f64
        }
    }

    /// TP / (TP + FN), 1 when the oracle never allows the skill.
    pub fn recall(&self) -> f64 {
        let d = self.true_positives + self.false_negatives;
        if d == 0 {
            1.0
        } else {
            self.true_positives as f64 / d as f64
        }
    }
}

/// Whether the model lets the skill named `skill` (a spec name) run in `state`; false
/// when the model has no such skill (it was never observed).
pub fn allows(model: &SkillModel, skill: &str, state: &[f64]) -> Result<bool, LearnError> {
    let Some(s) = model.skills.iter().find(|s| s.name == skill) else {
        return Ok(false);
    };
    let holding: Vec<&str> = model
        .holding(state)?
        .into_iter()
        .map(|i| model.symbols[i].name.as_str())
        .collect();
    Ok(s.partitions.iter().any(|p| {
        p.precondition
            .iter()
            .any(|c| c.iter().all(|n| holding.contains(&n.as_str())))
    }))
}

/// Agreement per given skill (`skills` as in the transitions) over `(state, oracle
/// flags)` pairs.
pub fn agreement(
    model: &SkillModel,
    skills: &[String],
    states: &[(Vec<f64>, Vec<bool>)],
) -> Result<Vec<Agreement>, LearnError> {
    let names = super::unique_names(skills);
    let mut out: Vec<Agreement> = skills
        .iter()
        .map(|s| Agreement {
            skill: s.clone(),
            true_positives: 0,
            false_positives: 0,
            false_negatives: 0,
        })
        .collect();
    for (state, flags) in states {
        for (a, name) in names.iter().enumerate() {
            let truth = flags.get(a).copied().unwrap_or(false);
            match (truth, allows(model, name, state)?) {
                (true, true) => out[a].true_positives += 1,
                (false, true) => out[a].false_positives += 1,
                (true, false) => out[a].false_negatives += 1,
                (false, false) => {}
            }
        }
    }
    Ok(out)
}
