//! Step 7: an outcome's True, False and stay sets (paper eqs. 3 and 4). True: the
//! symbols the outcome's data became, one per factor of its mask; False: the other
//! symbols of those factors whose grounding boxes do not overlap the new one; stay:
//! every symbol of every factor outside the mask.

use crate::skills::SkillModel;

/// The three sets of one outcome, as symbol names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutcomeSets {
    /// σ^True.
    pub becomes_true: Vec<String>,
    /// σ^False (eq. 3).
    pub becomes_false: Vec<String>,
    /// σ^stay.
    pub stay: Vec<String>,
}

/// Whether two open boxes intersect.
fn overlap(a: &crate::skills::Bounds, b: &crate::skills::Bounds) -> bool {
    (0..a.low.len()).all(|i| a.low[i] < b.high[i] && b.low[i] < a.high[i])
}

/// The sets of an outcome that makes `true_symbols` (indices into `model.symbols`,
/// whose factors are indices into `factors`) true.
pub fn outcome_sets(
    model: &SkillModel,
    factors: &[Vec<usize>],
    true_symbols: &[usize],
) -> OutcomeSets {
    let mut sets = OutcomeSets {
        becomes_true: Vec::new(),
        becomes_false: Vec::new(),
        stay: Vec::new(),
    };
    let in_mask: Vec<Option<usize>> = (0..factors.len())
        .map(|f| {
            true_symbols
                .iter()
                .copied()
                .find(|&s| model.factor_of(s) == Some(f))
        })
        .collect();
    for (s, sym) in model.symbols.iter().enumerate() {
        let Some(f) = model.factor_of(s) else {
            continue;
        };
        match in_mask.get(f).copied().flatten() {
            Some(t) if t == s => sets.becomes_true.push(sym.name.clone()),
            Some(t) => {
                if !overlap(&model.bounds(t), &model.bounds(s)) {
                    sets.becomes_false.push(sym.name.clone());
                }
            }
            None => sets.stay.push(sym.name.clone()),
        }
    }
    sets
}
