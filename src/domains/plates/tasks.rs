//! The plates tasks (paper 7.5 and 7.7, `domains.md`): the base task of Figure 8 with
//! the fairness assumptions of eq. 15, unrealizable specification 5 (Figure 15a), and
//! spec 5's repairs written as data: the enumeration repair the paper finds (Figure 15b)
//! and the degenerate suggestion of its synthesis-based repair (Figure 15c), kept for
//! the repair issue to reproduce the contrast.
//!
//! Tasks are written over location predicates (`blue_at_set`, …; [`predicates`]), the
//! given skills' names (`green_clean_to_set`, …) and the user variables `BluePerson`,
//! `GreenPerson`, so that they encode on any model of the plates: each predicate is
//! grounded by the plate's spot in its region (for models over the latent state, such
//! as the ground truth, where it is exactly the symbol `blue_set`) and by camera images
//! of the plate there with the other plate in each of its three regions (for models
//! learned from images, which sense through their projection: each image grounds to
//! the symbols containing its components, the three images are alternatives, so the
//! predicate says nothing about the other plate). The start of the model (at most one
//! symbol per factor, no skill running) is the encoder's.
//!
//! The fairness assumptions read the next state, `!a | green_set'`: whenever the
//! clean → set skill `a` runs, infinitely often it succeeds. The paper writes eq. 15 as
//! `a -> σ8` in one state; since a skill variable holds in the state its skill starts
//! from (eq. 2), where the plate is still clean, that reading says "infinitely often `a`
//! is not running". Here both readings give the same answers (a clean → set skill stays
//! executable only until it succeeds, so running it without pause forces success
//! either way), but only the primed one says what the paper means.

use super::model::{move_outcome, nothing_moves, symbol, STATE_VARIABLES};
use super::{BLUE, CLEAN, DIRTY, GREEN, PLATES, REGIONS, SET, SPOTS};
use crate::domains::{GrayImage, TaskFile, World};
use crate::skills::grounding::seeded;
use crate::skills::predicates::{ExampleImage, Unmatched};
use crate::skills::{Partition, Predicate, Predicates, Skill, SkillModel};
use serde::Serialize;

/// Which task: the base task or unrealizable specification 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Figure 8 with eq. 15: realizable.
    Base,
    /// Base plus "a person's plate, once set, stays set while they are there":
    /// unrealizable.
    Unreal5,
}

impl Variant {
    /// The task's file name.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Base => "base",
            Variant::Unreal5 => "unreal5",
        }
    }
}

/// The user variables (environment inputs), one per plate.
pub const PERSONS: [&str; 2] = ["BluePerson", "GreenPerson"];

/// The location predicate "`plate` is in region `r`" (`blue_at_set`, …).
pub fn at(plate: usize, r: u8) -> String {
    format!("{}_at_{}", PLATES[plate], REGIONS[r as usize])
}

/// The file name (relative to the tasks' folder) of the example image with blue in
/// region `b` and green in region `g`.
pub fn example_name(b: u8, g: u8) -> String {
    format!(
        "examples/blue_{}_green_{}.png",
        REGIONS[b as usize], REGIONS[g as usize]
    )
}

/// The nine example images: the camera's view of both plates at their spots (no
/// jitter), one per configuration, each rendered with its own fixed seed (the exposure
/// and pixel noise of one photograph).
pub fn example_images() -> Vec<(String, GrayImage)> {
    let mut out = Vec::new();
    for b in 0..3u8 {
        for g in 0..3u8 {
            let (bx, by) = SPOTS[BLUE][b as usize];
            let (gx, gy) = SPOTS[GREEN][g as usize];
            let mut rng = seeded(1000 + u64::from(3 * b + g));
            if let Some(im) = super::render::render(&[bx, by, gx, gy], &mut rng) {
                out.push((example_name(b, g), im));
            }
        }
    }
    out
}

/// The six location predicates: `plate` in region `r`, by its spot (over the plate's
/// two latent variables) and by the three example images with the plate there.
pub fn predicates() -> Vec<Predicate> {
    let mut out = Vec::new();
    for plate in [BLUE, GREEN] {
        for r in 0..3u8 {
            let (x, y) = SPOTS[plate][r as usize];
            let images = (0..3u8)
                .map(|o| {
                    if plate == BLUE {
                        example_name(r, o)
                    } else {
                        example_name(o, r)
                    }
                })
                .collect();
            out.push(Predicate {
                name: at(plate, r),
                variables: vec![
                    STATE_VARIABLES[2 * plate].to_string(),
                    STATE_VARIABLES[2 * plate + 1].to_string(),
                ],
                examples: vec![vec![x, y]],
                unmatched: Unmatched::Error,
                images,
                loaded: Vec::new(),
            });
        }
    }
    out
}

/// [`predicates`] with their example images decoded (for models that sense images).
pub fn predicates_loaded() -> Vec<Predicate> {
    let images = example_images();
    let mut p = Predicates::new(predicates());
    let mut load = |name: &str| -> Result<ExampleImage, String> {
        images
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, im)| ExampleImage {
                width: im.width,
                height: im.height,
                pixels: im.pixels.clone(),
            })
            .ok_or_else(|| format!("no example image `{name}`"))
    };
    // The names are the ones example_images renders, so loading cannot fail.
    match p.load_images(&mut load) {
        Ok(()) => p.predicates,
        Err(_) => predicates(),
    }
}

/// The predicates as `predicates.json` text.
pub fn predicates_json() -> String {
    // Plain strings and finite numbers always serialize.
    serde_json::to_string_pretty(&Predicates::new(predicates())).unwrap_or_default() + "\n"
}

/// A configuration: one location predicate per plate.
fn configuration(at_: &[u8]) -> String {
    format!("({} & {})", at(BLUE, at_[BLUE]), at(GREEN, at_[GREEN]))
}

/// The start of every task: both plates clean, the table waiting to be set. The paper
/// shows its initial setup only as a photograph (Figure 3d); this choice matters for
/// spec 5's synthesis-based suggestion, which "works" only from starts where the robot
/// can reach green clean with blue not set before the people trap it (see
/// [`synthesis_suggestion`]). The base task is realizable from every configuration too
/// (tested with [`task_text_with_starts`]).
pub fn initial_setup() -> World {
    World {
        at: vec![CLEAN, CLEAN],
    }
}

/// The task text of `variant` from the [`initial_setup`].
pub fn task_text(variant: Variant) -> String {
    task_text_with_starts(variant, &[initial_setup()])
}

/// The task text of `variant`: the environment starts in one of `starts`, fairness for
/// both clean → set skills, the four liveness goals of Figure 8, and for spec 5 the two
/// safety lines of Figure 15(a); over [`predicates`].
pub fn task_text_with_starts(variant: Variant, starts: &[World]) -> String {
    let mut t = String::new();
    t.push_str("# Baxter Plates, ");
    t.push_str(match variant {
        Variant::Base => "base task (paper Figure 8, fairness eq. 15)\n",
        Variant::Unreal5 => "unrealizable specification 5 (paper Figure 15a)\n",
    });
    t.push_str("[INPUT]\n");
    for p in PERSONS {
        t.push_str(p);
        t.push('\n');
    }
    t.push_str("\n[ENV_INIT]\n");
    let starts: Vec<String> = starts.iter().map(|w| configuration(&w.at)).collect();
    t.push_str(&starts.join(" | "));
    t.push_str("\n\n[ENV_LIVENESS]\n");
    for p in [GREEN, BLUE] {
        t.push_str(&format!("!{}_clean_to_set | {}'\n", PLATES[p], at(p, SET)));
    }
    if variant == Variant::Unreal5 {
        t.push_str("\n[SYS_TRANS]\n");
        for p in [BLUE, GREEN] {
            let (who, set) = (PERSONS[p], at(p, SET));
            t.push_str(&format!("({who} & {who}' & {set}) -> {set}'\n"));
        }
    }
    t.push_str("\n[SYS_LIVENESS]\n");
    for p in [BLUE, GREEN] {
        t.push_str(&format!("{} -> {}\n", PERSONS[p], at(p, SET)));
    }
    for p in [BLUE, GREEN] {
        t.push_str(&format!("!{} -> !{}\n", PERSONS[p], at(p, SET)));
    }
    t
}

/// The base task and spec 5, with their predicates and example images.
pub fn tasks() -> Vec<TaskFile> {
    [(Variant::Base, true), (Variant::Unreal5, false)]
        .into_iter()
        .map(|(v, realizable)| TaskFile {
            name: v.name().to_string(),
            text: task_text(v),
            predicates: Some(predicates_json()),
            images: example_images(),
            realizable,
        })
        .collect()
}

/// A repair written as data: skills to add to the model and skills to replace (same
/// name, new partitions), with what the paper says of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RepairData {
    /// The task it repairs.
    pub task: String,
    /// Which repair finds it: `enumeration` or `synthesis`.
    pub method: String,
    /// New skills.
    pub add: Vec<Skill>,
    /// Changed skills, each replacing the model's skill of the same name.
    pub replace: Vec<Skill>,
    /// Whether it is a repair a user wants (the synthesis one is not).
    pub wanted: bool,
    /// What it means, from the paper.
    pub note: String,
}

impl RepairData {
    /// `model` with this repair applied: replaced skills swapped in place, new ones
    /// appended.
    pub fn apply(&self, model: &SkillModel) -> SkillModel {
        let mut m = model.clone();
        for r in &self.replace {
            if let Some(s) = m.skills.iter_mut().find(|s| s.name == r.name) {
                *s = r.clone();
            } else {
                m.skills.push(r.clone());
            }
        }
        m.skills.extend(self.add.iter().cloned());
        m
    }
}

/// A reliable skill moving `plate` from `from` to `to` while the other plate is in
/// `other`.
fn new_skill(name: &str, plate: usize, from: u8, to: u8, other: u8) -> Skill {
    Skill {
        name: name.to_string(),
        partitions: vec![Partition {
            precondition: vec![vec![symbol(plate, from), symbol(1 - plate, other)]],
            outcomes: vec![move_outcome(plate, from, to, 1.0)],
        }],
    }
}

/// Spec 5's expected repair (enumeration, two skills; paper Figure 15b): blue set →
/// dirty while green is set, and green clean → set while blue is set.
pub fn expected_repair() -> RepairData {
    RepairData {
        task: Variant::Unreal5.name().into(),
        method: "enumeration".into(),
        add: vec![
            new_skill("blue_set_to_dirty_green_set", BLUE, SET, DIRTY, SET),
            new_skill("green_clean_to_set_blue_set", GREEN, CLEAN, SET, SET),
        ],
        replace: Vec::new(),
        wanted: true,
        note: "two new skills (paper Figure 15b, one of the 9 suggestions): move the blue \
               plate from set to dirty while the green plate is set, and the green plate \
               from clean to set while the blue plate is set"
            .into(),
    }
}

/// The synthesis-based repair's only suggestion for spec 5 (paper 7.7, Figure 15c):
/// make `green_clean_to_set` do nothing. It is valid symbolically because running it
/// forever then falsifies the fairness assumption `!green_clean_to_set |
/// green_set'`, so the robot "wins" without doing the task; not a repair a user wants.
/// It needs a start from which the robot reaches green clean with blue not set before
/// the people can keep blue set (both clean, [`initial_setup`], is one): from blue set
/// with `BluePerson` staying true the skill is never executable.
pub fn synthesis_suggestion() -> RepairData {
    let original = super::model::skills();
    let precondition = original
        .iter()
        .find(|s| s.name == "green_clean_to_set")
        .and_then(|s| s.partitions.first())
        .map(|p| p.precondition.clone())
        .unwrap_or_default();
    RepairData {
        task: Variant::Unreal5.name().into(),
        method: "synthesis".into(),
        add: Vec::new(),
        replace: vec![Skill {
            name: "green_clean_to_set".into(),
            partitions: vec![Partition {
                precondition,
                outcomes: vec![nothing_moves(1.0)],
            }],
        }],
        wanted: false,
        note: "degenerate (paper Figure 15c): green_clean_to_set reduced to its \
               nothing-moves outcome, which violates the fairness assumption \
               []<>(green_clean_to_set -> green_set') whenever the robot keeps running \
               it; the paper's unmodified Pacheck et al. (2020) repair instead restricts \
               BluePerson and GreenPerson"
            .into(),
    }
}
