//! The plates tasks (paper 7.5 and 7.7, `domains.md`): the base task of Figure 8 with
//! the fairness assumptions of eq. 15, unrealizable specification 5 (Figure 15a), and
//! spec 5's repairs written as data: the enumeration repair the paper finds (Figure 15b)
//! and the degenerate suggestion of its synthesis-based repair (Figure 15c), kept for
//! the repair issue to reproduce the contrast.
//!
//! Tasks are written over the ground-truth symbol and skill names (`blue_set`,
//! `green_clean_to_set`, …) and the user variables `BluePerson`, `GreenPerson`.
//!
//! The fairness assumptions read the next state, `!a | green_set'`: whenever the
//! clean → set skill `a` runs, infinitely often it succeeds. The paper writes eq. 15 as
//! `a -> σ8` in one state; since a skill variable holds in the state its skill starts
//! from (eq. 2), where the plate is still clean, that reading says "infinitely often `a`
//! is not running". Here both readings give the same answers (a clean → set skill stays
//! executable only until it succeeds, so running it without pause forces success
//! either way), but only the primed one says what the paper means.

use super::model::{move_outcome, nothing_moves, symbol};
use super::{BLUE, CLEAN, DIRTY, GREEN, PLATES, SET};
use crate::domains::{TaskFile, World};
use crate::skills::{Partition, Skill, SkillModel};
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

/// A configuration as a full assignment of the six symbols.
fn configuration(at: &[u8]) -> String {
    let lits: Vec<String> = (0..2)
        .flat_map(|p| {
            (0..3u8).map(move |r| {
                let s = symbol(p, r);
                if at[p] == r {
                    s
                } else {
                    format!("!{s}")
                }
            })
        })
        .collect();
    format!("({})", lits.join(" & "))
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

/// The task text of `variant` for `model` from the [`initial_setup`].
pub fn task_text(variant: Variant, model: &SkillModel) -> String {
    task_text_with_starts(variant, model, &[initial_setup()])
}

/// The task text of `variant` for `model`: the environment starts in one of `starts`,
/// no skill of `model` runs at the start (eq. 2 constrains only next states), fairness
/// for both clean → set skills, the four liveness goals of Figure 8, and for spec 5 the
/// two safety lines of Figure 15(a).
pub fn task_text_with_starts(variant: Variant, model: &SkillModel, starts: &[World]) -> String {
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
    t.push_str("\n\n[SYS_INIT]\n");
    for v in model.skill_vars() {
        t.push_str(&format!("!{}\n", v.name));
    }
    t.push_str("\n[ENV_LIVENESS]\n");
    for p in [GREEN, BLUE] {
        t.push_str(&format!(
            "!{}_clean_to_set | {}'\n",
            PLATES[p],
            symbol(p, SET)
        ));
    }
    if variant == Variant::Unreal5 {
        t.push_str("\n[SYS_TRANS]\n");
        for p in [BLUE, GREEN] {
            let (who, set) = (PERSONS[p], symbol(p, SET));
            t.push_str(&format!("({who} & {who}' & {set}) -> {set}'\n"));
        }
    }
    t.push_str("\n[SYS_LIVENESS]\n");
    for p in [BLUE, GREEN] {
        t.push_str(&format!("{} -> {}\n", PERSONS[p], symbol(p, SET)));
    }
    for p in [BLUE, GREEN] {
        t.push_str(&format!("!{} -> !{}\n", PERSONS[p], symbol(p, SET)));
    }
    t
}

/// The base task and spec 5 over the ground-truth model.
pub fn tasks() -> Vec<TaskFile> {
    let model = super::model::ground_truth();
    [(Variant::Base, true), (Variant::Unreal5, false)]
        .into_iter()
        .map(|(v, realizable)| TaskFile {
            name: v.name().to_string(),
            text: task_text(v, &model),
            predicates: None,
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
