//! The candidate skills of search-based repair, exactly as the paper's Algorithm 1
//! builds them (lines 1–4).
//!
//! * Σ⁺ (line 1): for every effect mask of the model (the factors an outcome changes:
//!   those it makes a symbol true on or clears), every combination of one value per
//!   factor of the mask, whichever skill the symbols came from. A factor's values are
//!   its symbols and, where the task's game reaches a state in which none of them
//!   holds (a *gap*: e.g. a block on the table where only its raised height has a
//!   symbol, because the data that would have made a symbol for the table was
//!   removed), also "none of them". Without gaps this is the paper's Σ⁺ exactly. An
//!   outcome that changes nothing (a failure that leaves every symbol as it was) has
//!   the empty mask; its only combination would be a skill that does nothing, which
//!   the system can already do by running no skill, so the empty mask contributes
//!   nothing.
//! * A candidate (lines 3–4) is an existing precondition set σ_pre(a) with a new effect
//!   σ ∈ Σ⁺ such that no existing skill has both that precondition set and that effect
//!   (the same True set and, for a factor σ clears, that factor's symbols in its False
//!   set). Precondition sets are compared as sets of combinations (partitions with
//!   equal sets give the same candidates once).
//! * A new skill with effect σ over mask M makes σ's symbols true, the other symbols
//!   of M's factors false (a factor holds one symbol at a time), and keeps every
//!   symbol of the other factors (eq. 3's False and stay sets).

use crate::skills::{Outcome, Partition, Skill, SkillModel};

/// One new effect σ ∈ Σ⁺: per factor of its mask, the symbol it makes true, or none
/// (it clears the factor).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Effect {
    /// (factor, symbol made true or `None`), in factor order.
    pub values: Vec<(usize, Option<usize>)>,
}

impl Effect {
    /// The symbols it makes true (its True set), in factor order.
    pub fn symbols(&self) -> Vec<usize> {
        self.values.iter().filter_map(|&(_, s)| s).collect()
    }

    /// The factors it clears (no symbol holds after it).
    pub fn cleared(&self) -> Vec<usize> {
        self.values
            .iter()
            .filter(|(_, s)| s.is_none())
            .map(|&(f, _)| f)
            .collect()
    }
}

/// A distinct precondition set of the model, with the partitions that have it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Precondition {
    /// The combinations, each as sorted symbol indices, sorted and without repeats.
    pub combos: Vec<Vec<usize>>,
    /// The spec's skill variables (indices into [`SkillModel::skill_vars`]) whose
    /// partition has exactly this set.
    pub owners: Vec<usize>,
}

/// A candidate new skill: an existing precondition set and a new effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Candidate {
    /// Index into [`CandidateSpace::preconditions`].
    pub precondition: usize,
    /// Index into [`CandidateSpace::effects`].
    pub effect: usize,
}

/// Σ⁺, the distinct precondition sets and the candidates built from them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CandidateSpace {
    /// Σ⁺, in the order the masks first appear in the model.
    pub effects: Vec<Effect>,
    /// The distinct precondition sets, in the order of their first partition.
    pub preconditions: Vec<Precondition>,
    /// Every candidate, precondition-major (all effects of the first set, then the
    /// next).
    pub candidates: Vec<Candidate>,
}

/// The sorted symbol indices of a list of names (validated models resolve every one).
fn indices(model: &SkillModel, names: &[String]) -> Vec<usize> {
    let mut out: Vec<usize> = names.iter().filter_map(|n| model.symbol_index(n)).collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// A partition's precondition set in normal form.
fn normal_precondition(model: &SkillModel, part: &Partition) -> Vec<Vec<usize>> {
    let mut combos: Vec<Vec<usize>> = part
        .precondition
        .iter()
        .map(|c| indices(model, c))
        .collect();
    combos.sort();
    combos.dedup();
    combos
}

/// The effect masks of the model: per outcome, the sorted factors of its True and
/// False sets; distinct, non-empty, in order of first appearance.
fn effect_masks(model: &SkillModel) -> Vec<Vec<usize>> {
    let mut masks: Vec<Vec<usize>> = Vec::new();
    for skill in &model.skills {
        for part in &skill.partitions {
            for o in &part.outcomes {
                let mut changed = indices(model, &o.becomes_true);
                changed.extend(indices(model, &o.becomes_false));
                let mut mask: Vec<usize> = changed
                    .into_iter()
                    .filter_map(|s| model.factor_of(s))
                    .collect();
                mask.sort_unstable();
                mask.dedup();
                if !mask.is_empty() && !masks.contains(&mask) {
                    masks.push(mask);
                }
            }
        }
    }
    masks
}

/// Every combination of one value per factor of `mask` (factor order; a factor's
/// symbols in model order, then "none" for a factor with a gap).
fn combinations(model: &SkillModel, mask: &[usize], gaps: &[bool]) -> Vec<Effect> {
    let mut out = vec![Effect { values: Vec::new() }];
    for &f in mask {
        let mut options: Vec<Option<usize>> = model.symbols_of(f).into_iter().map(Some).collect();
        if gaps.get(f).copied().unwrap_or(false) {
            options.push(None);
        }
        let mut next = Vec::with_capacity(out.len() * options.len());
        for e in &out {
            for &v in &options {
                let mut values = e.values.clone();
                values.push((f, v));
                next.push(Effect { values });
            }
        }
        out = next;
    }
    // An effect that makes nothing true and only clears is kept: it moves an object
    // into a gap. An effect over no factor at all is not an effect.
    out.retain(|e| !e.values.is_empty());
    out
}

/// Whether outcome `o` of the model already has effect `e`: the same True set, and
/// every factor `e` clears cleared by `o` too.
fn has_effect(model: &SkillModel, o: &Outcome, e: &Effect) -> bool {
    let mut want = e.symbols();
    want.sort_unstable();
    if indices(model, &o.becomes_true) != want {
        return false;
    }
    let cleared = indices(model, &o.becomes_false);
    e.cleared()
        .iter()
        .all(|&f| model.symbols_of(f).iter().all(|s| cleared.contains(s)))
}

impl CandidateSpace {
    /// Builds Σ⁺, the precondition sets and the candidates of a validated model;
    /// `gaps[f]` says whether factor `f` has a gap (see the module doc; all false for
    /// the paper's Σ⁺).
    pub fn new(model: &SkillModel, gaps: &[bool]) -> CandidateSpace {
        let mut effects: Vec<Effect> = Vec::new();
        for mask in effect_masks(model) {
            for e in combinations(model, &mask, gaps) {
                if !effects.contains(&e) {
                    effects.push(e);
                }
            }
        }
        let mut preconditions: Vec<Precondition> = Vec::new();
        // Per precondition set, the outcomes its partitions already have.
        let mut existing: Vec<Vec<&Outcome>> = Vec::new();
        for (k, v) in model.skill_vars().iter().enumerate() {
            let part = &model.skills[v.skill].partitions[v.partition];
            let combos = normal_precondition(model, part);
            let at = match preconditions.iter().position(|p| p.combos == combos) {
                Some(i) => i,
                None => {
                    preconditions.push(Precondition {
                        combos,
                        owners: Vec::new(),
                    });
                    existing.push(Vec::new());
                    preconditions.len() - 1
                }
            };
            preconditions[at].owners.push(k);
            existing[at].extend(&part.outcomes);
        }
        let mut candidates = Vec::new();
        for (p, have) in existing.iter().enumerate() {
            for (e, eff) in effects.iter().enumerate() {
                if !have.iter().any(|o| has_effect(model, o, eff)) {
                    candidates.push(Candidate {
                        precondition: p,
                        effect: e,
                    });
                }
            }
        }
        CandidateSpace {
            effects,
            preconditions,
            candidates,
        }
    }

    /// Number of candidates.
    pub fn len(&self) -> usize {
        self.candidates.len()
    }

    /// Whether there is no candidate.
    pub fn is_empty(&self) -> bool {
        self.candidates.is_empty()
    }

    /// The candidates whose precondition set is that of one of the skill variables
    /// `skills` (Algorithm 1's A_candidate-skills-n.o.t. for A_n.o.t = `skills`).
    pub fn with_preconditions_of(&self, skills: &[usize]) -> Vec<usize> {
        let sets: Vec<usize> = (0..self.preconditions.len())
            .filter(|&p| {
                self.preconditions[p]
                    .owners
                    .iter()
                    .any(|o| skills.contains(o))
            })
            .collect();
        (0..self.candidates.len())
            .filter(|&c| sets.contains(&self.candidates[c].precondition))
            .collect()
    }

    /// The class of effect `e`: the candidates with that effect.
    pub fn class(&self, e: usize) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&c| self.candidates[c].effect == e)
            .collect()
    }

    /// The skill that covers the class of effect `e`: that effect, with every
    /// precondition combination of the class's candidates. It offers the system every
    /// choice any candidate of the class offers, so if a set of candidates works, the
    /// set with some of them replaced by their classes' covers works too.
    pub fn class_skill(&self, model: &SkillModel, e: usize, name: &str) -> Option<Skill> {
        let members = self.class(e);
        let first = *members.first()?;
        let mut skill = self.skill(model, first, name);
        let mut combos: Vec<Vec<usize>> = members
            .iter()
            .flat_map(|&c| {
                self.preconditions[self.candidates[c].precondition]
                    .combos
                    .clone()
            })
            .collect();
        combos.sort();
        combos.dedup();
        let name_of = |s: usize| model.symbols[s].name.clone();
        skill.partitions[0].precondition = combos
            .iter()
            .map(|combo| combo.iter().map(|&s| name_of(s)).collect())
            .collect();
        Some(skill)
    }

    /// Whether candidate `c`'s precondition holds in the packed valuation `words`, where
    /// symbol `i` is bit `i` (as in the encoded spec).
    pub fn applicable(&self, c: usize, words: &[u64]) -> bool {
        let bit = |i: usize| words.get(i / 64).is_some_and(|w| w >> (i % 64) & 1 == 1);
        self.preconditions[self.candidates[c].precondition]
            .combos
            .iter()
            .any(|combo| combo.iter().all(|&s| bit(s)))
    }

    /// Candidate `c` as a skill of `model` named `name`: one partition with the
    /// precondition set and one outcome (frequency 1) setting the effect's symbols,
    /// clearing the other symbols of its factors and keeping every other symbol.
    pub fn skill(&self, model: &SkillModel, c: usize, name: &str) -> Skill {
        let cand = self.candidates[c];
        let name_of = |s: usize| model.symbols[s].name.clone();
        let effect = self.effects[cand.effect].symbols();
        let mask: Vec<usize> = self.effects[cand.effect]
            .values
            .iter()
            .map(|&(f, _)| f)
            .collect();
        let (mut becomes_false, mut stay) = (Vec::new(), Vec::new());
        for s in 0..model.symbols.len() {
            if effect.contains(&s) {
                continue;
            }
            match model.factor_of(s) {
                Some(f) if mask.contains(&f) => becomes_false.push(name_of(s)),
                _ => stay.push(name_of(s)),
            }
        }
        let precondition = self.preconditions[cand.precondition]
            .combos
            .iter()
            .map(|combo| combo.iter().map(|&s| name_of(s)).collect())
            .collect();
        Skill {
            name: name.to_string(),
            partitions: vec![Partition {
                precondition,
                outcomes: vec![Outcome {
                    frequency: 1.0,
                    becomes_true: effect.iter().map(|&s| name_of(s)).collect(),
                    becomes_false,
                    stay,
                }],
            }],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skills::{Factor, Grounding, Symbol};

    /// One factor `pos` with symbols a, b, c on a line; one skill a → b.
    fn line_model() -> SkillModel {
        let sym = |name: &str, x: f64| Symbol {
            name: name.into(),
            factor: "pos".into(),
            grounding: Grounding::Gaussian {
                mean: vec![x],
                covariance: vec![vec![0.01]],
            },
            bounds: None,
        };
        let outcome = |t: &str, f: &str| Outcome {
            frequency: 1.0,
            becomes_true: vec![t.into()],
            becomes_false: vec![f.into()],
            stay: vec![],
        };
        SkillModel {
            state_variables: vec!["x".into()],
            factors: vec![Factor {
                name: "pos".into(),
                variables: vec!["x".into()],
            }],
            symbols: vec![sym("a", 0.0), sym("b", 1.0), sym("c", 2.0)],
            skills: vec![Skill {
                name: "a_to_b".into(),
                partitions: vec![Partition {
                    precondition: vec![vec!["a".into()]],
                    outcomes: vec![outcome("b", "a")],
                }],
            }],
            projection: None,
        }
    }

    #[test]
    fn sigma_plus_and_candidates_follow_algorithm_1() {
        let m = line_model();
        let space = CandidateSpace::new(&m, &[false]);
        // One mask {pos}: Σ⁺ = {a}, {b}, {c}.
        assert_eq!(space.effects.len(), 3);
        assert_eq!(space.preconditions.len(), 1);
        // The existing skill already has ({a}, {b}).
        assert_eq!(space.len(), 2);
        let skill = space.skill(&m, 1, "new_1");
        let o = &skill.partitions[0].outcomes[0];
        assert_eq!(o.becomes_true, vec!["c".to_string()]);
        assert_eq!(o.becomes_false, vec!["a".to_string(), "b".to_string()]);
        assert!(o.stay.is_empty());
        assert_eq!(space.with_preconditions_of(&[0]), vec![0, 1]);
        assert!(space.with_preconditions_of(&[]).is_empty());
    }

    #[test]
    fn blocks_ground_truth_has_the_expected_spaces() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/datasets/blocks/ground_truth.skills.json"
        );
        let m = SkillModel::read_file(std::path::Path::new(path)).expect("model");
        let space = CandidateSpace::new(&m, &vec![false; m.factors.len()]);
        // Masks {gx,gy,gz} 12, {gx} 2, {gy,gz} 6, {gx,gy} 6, and per red/blue block
        // {xy,z} 6, {xy} 3: 44 effects.
        assert_eq!(space.effects.len(), 44);
        // Every candidate is new: no existing skill has its (precondition, True set).
        for c in &space.candidates {
            let pre = &space.preconditions[c.precondition];
            let mut eff = space.effects[c.effect].symbols();
            eff.sort_unstable();
            for &k in &pre.owners {
                let v = &m.skill_vars()[k];
                for o in &m.skills[v.skill].partitions[v.partition].outcomes {
                    assert_ne!(indices(&m, &o.becomes_true), eff);
                }
            }
        }
    }
}
