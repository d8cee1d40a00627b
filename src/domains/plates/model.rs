//! The ground-truth skill model of Baxter Plates over the latent state (plate centres
//! in pixels): what a perfect learner would find there (paper 3.2), and the model to use
//! before learning from images exists.
//!
//! * Factors: every skill moves one plate, changing its x and y together and nothing
//!   else, so the effect masks give two factors, `blue` (blue_x, blue_y) and `green`.
//! * Symbols: per factor, the values it takes after an effect: one symbol per (plate,
//!   region), six in all, each a Gaussian at the spot with the jitter's variance.
//! * Partitions: each skill has one start region and one effect from all its start
//!   states; the clean → set skills' "nothing moves" outcome starts from the same states,
//!   so it is a second, probabilistic outcome of the same partition (frequency 0.15),
//!   not a partition of its own. Six skills, six partitions.
//!
//! The paper (Table 1) reports 7 partitions and 9 symbols over 5 factors. Those come
//! from its image representation: five ICA components in which the plates' positions
//! are entangled (its Figure 6: "we need to view combinations of symbols to know the
//! location of the plates"), so that one skill's effect on the components differed with
//! the other plate's position and was split in two. The paper does not say which skill;
//! it writes both clean → set skills unsplit (eqs. 10, 11, 15 and the spec-5 repair), so
//! the split is one of the other four. Over the latent state the structure gives 6.
//! Reassuringly, the encoder's line count for the paper's shape (7 partitions, 9 symbols
//! in 5 factors) is 7 + 8 + 2·(9 − 5) + 2·(7 − 1) = 35, the paper's figure; ours is
//! 6 + 7 + 2·(6 − 2) + 2·(6 − 1) = 31.

use super::{BLUE, CLEAN, DIRTY, FAILURE_PROBABILITY, GREEN, SET};
use super::{JITTER_SD, PLATES, REGIONS, SKILLS, SPOTS};
use crate::skills::{Factor, Grounding, Outcome, Partition, Skill, SkillModel, Symbol};

/// The latent state variables, in observation order.
pub const STATE_VARIABLES: [&str; 4] = ["blue_x", "blue_y", "green_x", "green_y"];

/// The symbol of `plate` in region `r`: `blue_clean`, `green_set`, ….
pub fn symbol(plate: usize, r: u8) -> String {
    format!("{}_{}", PLATES[plate], REGIONS[r as usize])
}

/// All six symbols, plate by plate, regions in world order.
pub fn symbols() -> Vec<String> {
    (0..2)
        .flat_map(|p| (0..3u8).map(move |r| symbol(p, r)))
        .collect()
}

/// A one-outcome partition's outcome moving `plate` from `from` to `to`: `to` becomes
/// true, `from` false, every other symbol stays (as the paper's eq. 11 lists them).
pub fn move_outcome(plate: usize, from: u8, to: u8, frequency: f64) -> Outcome {
    let (t, f) = (symbol(plate, to), symbol(plate, from));
    Outcome {
        frequency,
        stay: symbols()
            .into_iter()
            .filter(|s| *s != t && *s != f)
            .collect(),
        becomes_true: vec![t],
        becomes_false: vec![f],
    }
}

/// The failed outcome: nothing moves, every symbol stays.
pub fn nothing_moves(frequency: f64) -> Outcome {
    Outcome {
        frequency,
        becomes_true: Vec::new(),
        becomes_false: Vec::new(),
        stay: symbols(),
    }
}

/// A precondition: `plate` in `from` and the other plate in one of `others` (all three
/// regions when the skill does not care, which needs no symbol of the other plate).
fn precondition(plate: usize, from: u8, others: &[u8]) -> Vec<Vec<String>> {
    let own = symbol(plate, from);
    if others.len() == 3 {
        return vec![vec![own]];
    }
    let other = 1 - plate;
    others
        .iter()
        .map(|&r| vec![own.clone(), symbol(other, r)])
        .collect()
}

/// The six skills with the oracle's restrictions as preconditions.
pub fn skills() -> Vec<Skill> {
    let all = [CLEAN, SET, DIRTY];
    let regions_of_other = |skill: usize| -> Vec<u8> {
        match skill {
            // Green clean → set: not while blue is set.
            3 => vec![CLEAN, DIRTY],
            // Green dirty → clean: not while blue is dirty or clean.
            5 => vec![SET],
            // Blue set → dirty: not while green is set.
            1 => vec![CLEAN, DIRTY],
            _ => all.to_vec(),
        }
    };
    SKILLS
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (plate, from) = (i / 3, (i % 3) as u8);
            let to = super::next_region(from);
            let outcomes = if from == CLEAN {
                vec![
                    move_outcome(plate, from, to, 1.0 - FAILURE_PROBABILITY),
                    nothing_moves(FAILURE_PROBABILITY),
                ]
            } else {
                vec![move_outcome(plate, from, to, 1.0)]
            };
            Skill {
                name: name.to_string(),
                partitions: vec![Partition {
                    precondition: precondition(plate, from, &regions_of_other(i)),
                    outcomes,
                }],
            }
        })
        .collect()
}

/// The ground-truth model: two factors, six Gaussian symbols (mean at the spot,
/// covariance the jitter's, so the ±5 sd box holds every observation, whose jitter is
/// bounded by 3 sd), six skills of one partition each.
pub fn ground_truth() -> SkillModel {
    let var = JITTER_SD * JITTER_SD;
    let factors = [BLUE, GREEN]
        .iter()
        .map(|&p| Factor {
            name: PLATES[p].to_string(),
            variables: vec![format!("{}_x", PLATES[p]), format!("{}_y", PLATES[p])],
        })
        .collect();
    let symbols = (0..2)
        .flat_map(|p| {
            (0..3u8).map(move |r| {
                let (x, y) = SPOTS[p][r as usize];
                Symbol {
                    name: symbol(p, r),
                    factor: PLATES[p].to_string(),
                    grounding: Grounding::Gaussian {
                        mean: vec![x, y],
                        covariance: vec![vec![var, 0.0], vec![0.0, var]],
                    },
                    bounds: None,
                }
            })
        })
        .collect();
    SkillModel {
        state_variables: STATE_VARIABLES.iter().map(|s| s.to_string()).collect(),
        factors,
        symbols,
        skills: skills(),
        projection: None,
    }
}
