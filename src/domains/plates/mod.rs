//! Baxter Plates (`domains.md`, paper 7.1–7.7): two plates, a blue square and a green
//! oval, each in one of three table regions (clean, set, dirty), moved by six skills;
//! both clean → set skills fail with probability 0.15 and then nothing moves. The
//! robot's sensor is a fixed camera above the table: [`Plates::observe`] gives the
//! latent continuous state (each plate's centre in image pixels, with a few pixels of
//! jitter) and [`Plates::render`] draws the 120 × 72 greyscale image of it
//! ([`render`]), which is what the learner will see (after ICA).
//!
//! Regions are large table areas and each plate has its own spot in each, so the two
//! plates may share a region without overlapping: all nine configurations are valid
//! (the paper's restrictions, e.g. "green dirty → clean is not executable while blue is
//! dirty", presuppose both plates in one region, and its repair for spec 5 has both
//! set). World indices: plates 0 blue, 1 green; regions 0 clean, 1 set, 2 dirty.
//!
//! The ground-truth model ([`model`]) is grounded over the latent state; the tasks
//! (base and unrealizable spec 5) and spec 5's expected repairs are in [`tasks`].

pub mod model;
pub mod render;
pub mod tasks;

use super::{Domain, ExpectedRepair, GrayImage, TaskFile, World};
use crate::skills::{ChaCha, SkillModel};
use rand::Rng;

/// The plates, in world order.
pub const PLATES: [&str; 2] = ["blue", "green"];
/// Index of the blue (square) plate.
pub const BLUE: usize = 0;
/// Index of the green (oval) plate.
pub const GREEN: usize = 1;
/// The regions, in world order.
pub const REGIONS: [&str; 3] = ["clean", "set", "dirty"];
/// Region index of clean.
pub const CLEAN: u8 = 0;
/// Region index of set.
pub const SET: u8 = 1;
/// Region index of dirty.
pub const DIRTY: u8 = 2;

/// The given skills, in order: skill `3·plate + r` moves `plate` from region `r` to
/// region `(r + 1) mod 3` (clean → set → dirty → clean).
pub const SKILLS: [&str; 6] = [
    "blue_clean_to_set",
    "blue_set_to_dirty",
    "blue_dirty_to_clean",
    "green_clean_to_set",
    "green_set_to_dirty",
    "green_dirty_to_clean",
];

/// Transitions in the data set. The paper's robot recorded 100; from 100 rows a
/// clean → set skill runs about 10 times and so, failing with p = 0.15, shows no failure
/// at all on one seed in four (49 of 200 seeds), and no learner can model an outcome it
/// never saw. From 500 rows each clean → set skill runs at least 43 times on each of
/// 200 seeds and fails at least once on every one of them.
pub const TRANSITIONS: usize = 500;

/// Probability that a clean → set skill fails, leaving both plates where they were.
pub const FAILURE_PROBABILITY: f64 = 0.15;

/// Image width in pixels (paper 7.3: images resized to 120 × 72).
pub const WIDTH: usize = 120;
/// Image height in pixels.
pub const HEIGHT: usize = 72;

/// The centre (x, y) in image pixels (x to the right, y down) of each plate's spot in
/// each region, `[plate][region]`. Dirty is the table's top left, clean its top right,
/// set the bottom middle (towards the diner); within a region the green spot is 26 px to
/// the right of the blue one, more than the two half-widths (6 and 9) plus twice the
/// jitter bound ([`JITTER_MAX`]), so the plates never overlap.
pub const SPOTS: [[(f64, f64); 3]; 2] = [
    [(78.0, 17.0), (46.0, 53.0), (16.0, 17.0)],
    [(104.0, 17.0), (72.0, 53.0), (42.0, 17.0)],
];

/// Standard deviation of the jitter of a plate's centre, per coordinate, in pixels.
pub const JITTER_SD: f64 = 1.0;
/// The jitter's bound: it is a scaled sum of three uniforms (a bell-shaped
/// Irwin–Hall), so it never exceeds ±3 sd and always stays inside the ±5 sd grounding
/// box of the ground-truth symbols.
pub const JITTER_MAX: f64 = 3.0 * JITTER_SD;

/// Where an invalid world's plates are observed: far off camera, so no symbol holds
/// there and nothing is drawn (the trait has no error channel for worlds the caller
/// built wrongly).
const OFF_CAMERA: f64 = -1000.0;

/// The Baxter Plates simulator.
#[derive(Clone, Copy, Debug, Default)]
pub struct Plates;

/// The plate a skill moves and the region it starts from.
pub fn skill_plate_region(skill: usize) -> Option<(usize, u8)> {
    (skill < SKILLS.len()).then_some((skill / 3, (skill % 3) as u8))
}

/// The region after `r` in the cycle clean → set → dirty → clean.
pub fn next_region(r: u8) -> u8 {
    (r + 1) % 3
}

/// Whether `w` is a plates world: two plates, each in a region below 3.
pub fn valid(w: &World) -> bool {
    w.at.len() == 2 && w.at.iter().all(|&r| r < 3)
}

/// All nine configurations, blue's region varying slowest.
pub fn worlds() -> Vec<World> {
    (0..3u8)
        .flat_map(|b| (0..3u8).map(move |g| World { at: vec![b, g] }))
        .collect()
}

/// The oracle for one skill (paper 7.2): its plate must be in its start region, and
/// green clean → set is not executable while blue is set, green dirty → clean not while
/// blue is dirty or clean, blue set → dirty not while green is set.
pub fn executable(w: &World, skill: usize) -> bool {
    let Some((plate, from)) = skill_plate_region(skill) else {
        return false;
    };
    if !valid(w) || w.at[plate] != from {
        return false;
    }
    let (blue, green) = (w.at[BLUE], w.at[GREEN]);
    match skill {
        3 => blue != SET,
        5 => blue == SET,
        1 => green != SET,
        _ => true,
    }
}

/// A bell-shaped draw with mean 0 and standard deviation 1, bounded by ±√(3n): the sum
/// of `n` uniforms (Irwin–Hall), centred and scaled. Only additions, multiplications and a correctly rounded square
/// root, so the stream of values is the same on every platform (unlike Box–Muller's
/// logarithm and cosine), which keeps the rendered images bit for bit reproducible.
pub(crate) fn bell(rng: &mut ChaCha, n: u32) -> f64 {
    let sum: f64 = (0..n).map(|_| rng.gen::<f64>()).sum();
    (sum - f64::from(n) / 2.0) * (12.0 / f64::from(n)).sqrt()
}

impl Plates {
    /// The possible worlds after `skill` in `w` with their probabilities; empty when it
    /// is not executable.
    pub fn outcomes(w: &World, skill: usize) -> Vec<(f64, World)> {
        let Some((plate, from)) = skill_plate_region(skill) else {
            return Vec::new();
        };
        if !executable(w, skill) {
            return Vec::new();
        }
        let mut moved = w.clone();
        moved.at[plate] = next_region(from);
        if from == CLEAN {
            vec![
                (1.0 - FAILURE_PROBABILITY, moved),
                (FAILURE_PROBABILITY, w.clone()),
            ]
        } else {
            vec![(1.0, moved)]
        }
    }
}

impl Domain for Plates {
    fn name(&self) -> &'static str {
        "plates"
    }

    fn state_variables(&self) -> Vec<String> {
        model::STATE_VARIABLES
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn places(&self) -> Vec<super::Place> {
        let mut out = Vec::new();
        for (p, spots) in SPOTS.iter().enumerate() {
            for (r, &(x, y)) in spots.iter().enumerate() {
                out.push(super::Place {
                    object: PLATES[p].to_string(),
                    name: REGIONS[r].to_string(),
                    xy: [x, y],
                });
            }
        }
        out
    }

    fn transitions(&self) -> usize {
        TRANSITIONS
    }

    fn skills(&self) -> Vec<String> {
        SKILLS.iter().map(|s| s.to_string()).collect()
    }

    fn random_world(&self, rng: &mut ChaCha) -> World {
        World {
            at: vec![rng.gen_range(0..3u8), rng.gen_range(0..3u8)],
        }
    }

    fn executable(&self, world: &World) -> Vec<bool> {
        (0..SKILLS.len()).map(|s| executable(world, s)).collect()
    }

    /// A skill that is not executable in `world` (or out of range) leaves it unchanged
    /// and draws nothing; a clean → set skill draws one uniform to decide whether it
    /// fails.
    fn execute(&self, world: &World, skill: usize, rng: &mut ChaCha) -> World {
        let outcomes = Plates::outcomes(world, skill);
        match outcomes.as_slice() {
            [] => world.clone(),
            [(_, only)] => only.clone(),
            [(p, first), (_, second), ..] => {
                if rng.gen::<f64>() < *p {
                    first.clone()
                } else {
                    second.clone()
                }
            }
        }
    }

    /// Each plate's centre at its spot plus jitter (sd [`JITTER_SD`], bounded by
    /// [`JITTER_MAX`]), as `blue_x, blue_y, green_x, green_y`; two draws of the jitter
    /// per plate, x first. An invalid world observes as both plates off camera.
    fn observe(&self, world: &World, rng: &mut ChaCha) -> Vec<f64> {
        if !valid(world) {
            return vec![OFF_CAMERA; 4];
        }
        let mut out = Vec::with_capacity(4);
        for (plate, &r) in world.at.iter().enumerate() {
            let (x, y) = SPOTS[plate][r as usize];
            out.push(x + JITTER_SD * bell(rng, 3));
            out.push(y + JITTER_SD * bell(rng, 3));
        }
        out
    }

    /// The camera image of a latent state (see [`render`]); `None` when the state is not
    /// four finite numbers.
    fn render(&self, state: &[f64], rng: &mut ChaCha) -> Option<GrayImage> {
        render::render(state, rng)
    }

    fn ground_truth(&self) -> SkillModel {
        model::ground_truth()
    }

    fn tasks(&self) -> Vec<TaskFile> {
        tasks::tasks()
    }

    fn expected_repairs(&self) -> Vec<ExpectedRepair> {
        let r = tasks::expected_repair();
        vec![ExpectedRepair {
            task: r.task,
            note: r.note,
            add: r.add,
        }]
    }
}

#[cfg(test)]
mod tests;
