//! The simulated robot domains of the paper's section 7 (Baxter Blocks, Baxter Plates,
//! Kinova Vials; see `../shared/design/domains.md`): each generates the kind of data the
//! real robots produced (noisy continuous states before and after randomly executed
//! skills, and which skills were executable), carries its ground-truth skill model and
//! tasks, and runs a synthesized strategy in closed loop.
//!
//! This module knows the skill model and the spec only as data (`skills`, `spec`); it
//! never looks inside the solver.

pub mod blocks;
pub mod bundle;
pub mod collect;
pub mod dataset;
pub mod draw;
pub mod image;
pub mod layout;
pub mod plates;
pub mod simulate;
pub mod tasks;
pub mod vials;

#[cfg(test)]
mod tests;

use crate::skills::{ChaCha, Skill, SkillModel};
use serde::{Deserialize, Serialize};

/// A discrete configuration of a domain: the location (region) index of every object,
/// in the domain's object order (blocks: red, blue, green; plates: blue, green; vials:
/// green, red, yellow). Location indices are the domain's own (see its module).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct World {
    /// Location index per object.
    pub at: Vec<u8>,
}

/// A greyscale image, row-major, one byte per pixel (plates render 120 × 72).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GrayImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` grey levels, row by row.
    pub pixels: Vec<u8>,
}

/// One task file of a domain: the base task or one of the unrealizable variants.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskFile {
    /// Short name used for the file (`base`, `unreal1`, …).
    pub name: String,
    /// The task in `.structuredslugs` syntax over symbol names, skill names and user
    /// variables (or over predicates, see `predicates`).
    pub text: String,
    /// Example-grounded predicates the task uses, as `predicates.json` text, if any.
    pub predicates: Option<String>,
    /// The example images those predicates name (file names relative to the task's
    /// folder, as the predicates write them), for models that sense images.
    pub images: Vec<(String, GrayImage)>,
    /// Whether the ground-truth model plus this task is realizable.
    pub realizable: bool,
}

/// A simulated domain. Everything random takes the caller's seeded generator, so that a
/// run is reproducible bit for bit.
pub trait Domain: Send + Sync {
    /// Its name as the command line and `datasets/` spell it (`blocks`, `plates`, `vials`).
    fn name(&self) -> &'static str;
    /// Names of the continuous state variables, in the order of [`Domain::observe`]'s
    /// vector (and of the transitions CSV's columns).
    fn state_variables(&self) -> Vec<String>;
    /// Names of the given (unpartitioned) skills, in a fixed order; skill arguments
    /// below index this list.
    fn skills(&self) -> Vec<String>;
    /// A valid random configuration (the start of a data-collection episode).
    fn random_world(&self, rng: &mut ChaCha) -> World;
    /// The oracle: which skills are executable in `world`, one flag per skill.
    fn executable(&self, world: &World) -> Vec<bool>;
    /// Executes skill `skill` in `world` (which the caller has checked executable), with
    /// the domain's nondeterminism; returns the configuration after it.
    fn execute(&self, world: &World, skill: usize, rng: &mut ChaCha) -> World;
    /// The noisy continuous state a sensor reads in `world`.
    fn observe(&self, world: &World, rng: &mut ChaCha) -> Vec<f64>;
    /// The camera image of a continuous state, for domains observed by camera (plates);
    /// `None` for the others.
    fn render(&self, _state: &[f64], _rng: &mut ChaCha) -> Option<GrayImage> {
        None
    }
    /// The ground-truth skill model: the symbols and skill partitions a perfect learner
    /// would find, with groundings over [`Domain::state_variables`].
    fn ground_truth(&self) -> SkillModel;
    /// The base task and the unrealizable variants of `domains.md`.
    fn tasks(&self) -> Vec<TaskFile>;
    /// The skill model task `task` (a [`TaskFile::name`]) is posed over: the ground
    /// truth unless a variant changes the skills or the data (blocks' specs 3 and 4).
    fn task_model(&self, _task: &str) -> SkillModel {
        self.ground_truth()
    }
    /// How task `task`'s model differs from the domain's model, said so that it can be
    /// applied to a *learned* model too ([`Domain::task_model`] applies it to the ground
    /// truth).
    fn model_change(&self, _task: &str) -> ModelChange {
        ModelChange::Unchanged
    }
    /// The repair `domains.md` expects for each unrealizable task, as data.
    fn expected_repairs(&self) -> Vec<ExpectedRepair> {
        Vec::new()
    }
    /// How many transitions its data set has (paper Table 1).
    fn transitions(&self) -> usize {
        100
    }
    /// The named places objects can be at, for pictures: per object (world order) and
    /// location, the object's name, the location's name and its noise-free (x, y)
    /// (`<object>_x`, `<object>_y`). Empty for a domain without such coordinates.
    fn places(&self) -> Vec<Place> {
        Vec::new()
    }
}

/// A named place an object can be at (see [`Domain::places`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    /// The object's name (the prefix of its state variables).
    pub object: String,
    /// The location's name as symbols and predicates spell it.
    pub name: String,
    /// Its noise-free `<object>_x` and `<object>_y`.
    pub xy: [f64; 2],
}

/// How a task variant changes the domain's skill model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ModelChange {
    /// The model as it is.
    Unchanged,
    /// The model without this skill (blocks' spec 3): same symbols, one skill fewer.
    WithoutSkill(String),
    /// The model learned from the data without this skill's transitions (blocks' spec
    /// 4): symbols only its effects created are gone too.
    WithoutData(String),
}

/// The repair expected for one unrealizable task: skills which, added to the task's
/// model, make it realizable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectedRepair {
    /// The task (a [`TaskFile::name`]).
    pub task: String,
    /// What the paper suggests, in words.
    pub note: String,
    /// The skills to add, over the task model's symbols.
    pub add: Vec<Skill>,
}

/// The names of the domains, in the order `taskrepair datasets` writes them.
pub fn names() -> Vec<&'static str> {
    vec!["blocks", "plates", "vials"]
}

/// The domain called `name`, if there is one.
pub fn by_name(name: &str) -> Option<Box<dyn Domain>> {
    match name {
        "blocks" => Some(Box::new(blocks::Blocks::new())),
        "plates" => Some(Box::new(plates::Plates)),
        "vials" => Some(Box::new(vials::Vials::new())),
        _ => None,
    }
}
