//! Baxter Blocks (`domains.md`): three blocks (red, blue on the left arm's locations A,
//! AT, D, E; green on the right arm's F, G, C, B), sensed as x, y, z each with 4 mm
//! noise; eight given skills, two of them nondeterministic (`f_to_c` slips to G with
//! probability 0.3, `g_to_c` stays at G with probability 0.4).
//!
//! Locations (world indices): red and blue 0 A, 1 AT, 2 D, 3 E; green 0 F, 1 G, 2 C, 3 B.

use super::layout::{
    derive_model, derive_skill, pick, Layout, Location, Object, Outcomes, SkillSet,
};
use super::tasks::{one_moves, Pred, TaskText};
use super::{Domain, ExpectedRepair, ModelChange, TaskFile, World};
use crate::skills::predicates::Unmatched;
use crate::skills::{ChaCha, SkillModel};
use rand::Rng;

const A: u8 = 0;
const AT: u8 = 1;
const D: u8 = 2;
const E: u8 = 3;
const F: u8 = 0;
const G: u8 = 1;
const C: u8 = 2;
const B: u8 = 3;
const RED: usize = 0;
const BLUE: usize = 1;
const GREEN: usize = 2;

/// The given skills, in order.
pub const SKILLS: [&str; 8] = [
    "d_to_a", "e_to_a", "a_to_d", "a_to_e", "f_to_c", "g_to_c", "c_to_b", "b_to_f",
];

/// Index of `c_to_b` in [`SKILLS`] (removed in specs 3 and 4).
const C_TO_B: usize = 6;

/// The Baxter Blocks simulator.
#[derive(Clone, Debug)]
pub struct Blocks {
    layout: Layout,
}

impl Default for Blocks {
    fn default() -> Self {
        Self::new()
    }
}

fn loc(name: &'static str, coords: [f64; 3]) -> Location {
    Location {
        name,
        coords: coords.to_vec(),
    }
}

impl Blocks {
    /// The domain with the coordinates of `domains.md`.
    pub fn new() -> Blocks {
        let left = || {
            vec![
                loc("A", [0.65, 0.10, 0.00]),
                loc("AT", [0.65, 0.10, 0.05]),
                loc("D", [0.55, 0.30, 0.00]),
                loc("E", [0.75, 0.30, 0.00]),
            ]
        };
        let obj = |name, locations| Object {
            name,
            axes: vec!["x", "y", "z"],
            locations,
        };
        Blocks {
            layout: Layout {
                objects: vec![
                    obj("red", left()),
                    obj("blue", left()),
                    obj(
                        "green",
                        vec![
                            loc("F", [0.55, -0.45, 0.00]),
                            loc("G", [0.70, -0.45, 0.00]),
                            loc("C", [0.70, -0.30, 0.08]),
                            loc("B", [0.70, -0.15, 0.00]),
                        ],
                    ),
                ],
                noise_sd: 0.004,
            },
        }
    }

    /// The objects, locations and noise.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Every valid configuration: red and blue at distinct locations, AT only on a
    /// block at A; green anywhere. 32 worlds.
    pub fn worlds() -> Vec<World> {
        let mut out = Vec::new();
        for r in 0..4u8 {
            for b in 0..4u8 {
                let ok = r != b && (r != AT || b == A) && (b != AT || r == A);
                if ok {
                    for g in 0..4u8 {
                        out.push(World { at: vec![r, b, g] });
                    }
                }
            }
        }
        out
    }

    /// The outcomes of skill `s` (index into [`SKILLS`]) in `w`.
    pub fn outcomes(w: &World, s: usize) -> Outcomes {
        let moved = |o: usize, to: u8| {
            let mut post = w.clone();
            post.at[o] = to;
            post
        };
        let (r, b, g) = (w.at[RED], w.at[BLUE], w.at[GREEN]);
        let other = |o: usize| if o == RED { BLUE } else { RED };
        match s {
            // d_to_a, e_to_a: the block at D (E) to A, or onto AT when A is taken.
            0 | 1 => {
                let from = if s == 0 { D } else { E };
                let Some(o) = [RED, BLUE].into_iter().find(|&o| w.at[o] == from) else {
                    return Vec::new();
                };
                if r == AT || b == AT {
                    return Vec::new();
                }
                let to = if w.at[other(o)] == A { AT } else { A };
                vec![(1.0, moved(o, to))]
            }
            // a_to_d, a_to_e: the top block at A/AT to D (E), when that is free.
            2 | 3 => {
                let to = if s == 2 { D } else { E };
                if r == to || b == to {
                    return Vec::new();
                }
                let top = [RED, BLUE]
                    .into_iter()
                    .find(|&o| w.at[o] == AT)
                    .or_else(|| [RED, BLUE].into_iter().find(|&o| w.at[o] == A));
                match top {
                    Some(o) => vec![(1.0, moved(o, to))],
                    None => Vec::new(),
                }
            }
            4 if g == F => vec![(0.7, moved(GREEN, C)), (0.3, moved(GREEN, G))],
            5 if g == G => vec![(0.6, moved(GREEN, C)), (0.4, w.clone())],
            6 if g == C => vec![(1.0, moved(GREEN, B))],
            7 if g == B => vec![(1.0, moved(GREEN, F))],
            _ => Vec::new(),
        }
    }

    fn skill_set() -> SkillSet<'static> {
        SkillSet {
            names: SKILLS.iter().map(|s| s.to_string()).collect(),
            outcomes: &Blocks::outcomes,
        }
    }

    /// The model learned from data without any `c_to_b` transition (spec 4): no symbol
    /// for green at B's y, no symbol for green on the table's z, and `b_to_f`, whose start
    /// (B) no symbol describes any more, can never run.
    pub fn model_without_c_to_b_data(&self) -> SkillModel {
        let data: Vec<usize> = (0..SKILLS.len()).filter(|&s| s != C_TO_B).collect();
        derive_model(&self.layout, &Self::worlds(), &Self::skill_set(), &data).0
    }

    /// The ground-truth model without the skill `c_to_b` (spec 3: same symbols).
    pub fn model_without_c_to_b(&self) -> SkillModel {
        let mut m = self.ground_truth();
        m.skills.retain(|s| s.name != SKILLS[C_TO_B]);
        m
    }

    /// The repair of specs 1-4 over a model's symbols: one skill moving green from C
    /// to F (derived like the given skills, so its precondition is green's y at C).
    fn c_to_f(&self, data: &[usize]) -> crate::skills::Skill {
        let worlds = Self::worlds();
        let (_, voc) = derive_model(&self.layout, &worlds, &Self::skill_set(), data);
        derive_skill(&voc, &self.layout, &worlds, "c_to_f", &|w: &World| {
            if w.at[GREEN] == C {
                let mut post = w.clone();
                post.at[GREEN] = F;
                vec![(1.0, post)]
            } else {
                Vec::new()
            }
        })
    }

    /// The location predicates (example states) of every block, over all three axes.
    /// A factor with no symbol containing the example means no symbol of it holds: the
    /// model without `c_to_b` data has no symbol for green's height on the table, so
    /// there "green at F" is green's x, y at F and none of its height symbols. `with_b`
    /// leaves out green at B, which that model cannot ground at all.
    fn predicates(&self, with_b: bool) -> Vec<Pred> {
        let mut out = Vec::new();
        for (o, ob) in self.layout.objects.iter().enumerate() {
            for l in &ob.locations {
                if o == GREEN && l.name == "B" && !with_b {
                    continue;
                }
                out.push(Pred {
                    name: format!("{}_at_{}", ob.name, l.name),
                    variables: ob.axes.iter().map(|a| format!("{}_{a}", ob.name)).collect(),
                    example: l.coords.clone(),
                    unmatched: Unmatched::None,
                });
            }
        }
        out
    }

    /// The base task (Figure 7) with `extra` system safety lines and the one-block rule
    /// when `one` is set.
    fn task(&self, name: &str, with_b: bool, extra: &[String]) -> TaskText {
        let preds = self.predicates(with_b);
        let mut t = TaskText::new(name, preds.clone());
        t.inputs.push("Switch".into());
        // Every valid start with green not at B (spec 1 forbids B from the first step).
        let starts: Vec<String> = Self::worlds()
            .iter()
            .filter(|w| w.at[GREEN] != B)
            .map(|w| {
                let names: Vec<String> = (0..3)
                    .map(|o| {
                        let ob = &self.layout.objects[o];
                        format!("{}_at_{}", ob.name, ob.locations[w.at[o] as usize].name)
                    })
                    .collect();
                format!("({})", names.join(" & "))
            })
            .collect();
        t.env_init.push(starts.join(" | "));
        t.env_liveness.push("f_to_c -> green_at_C".into());
        t.env_liveness.push("g_to_c -> green_at_C".into());
        t.sys_liveness
            .push("Switch -> (red_at_A & blue_at_AT & green_at_F)".into());
        t.sys_liveness
            .push("!Switch -> (red_at_AT & blue_at_A & green_at_C)".into());
        t.sys_trans.extend(extra.iter().cloned());
        if !extra.is_empty() || name != "base" {
            let groups: Vec<Vec<String>> = [RED, BLUE, GREEN]
                .iter()
                .map(|&o| {
                    preds
                        .iter()
                        .filter(|p| {
                            p.name
                                .starts_with(&format!("{}_at_", self.layout.objects[o].name))
                        })
                        .map(|p| p.name.clone())
                        .collect()
                })
                .collect();
            t.sys_trans.extend(one_moves(&groups));
        }
        t
    }
}

impl Domain for Blocks {
    fn name(&self) -> &'static str {
        "blocks"
    }

    fn state_variables(&self) -> Vec<String> {
        self.layout.state_variables()
    }

    fn places(&self) -> Vec<super::Place> {
        self.layout.places()
    }

    fn skills(&self) -> Vec<String> {
        SKILLS.iter().map(|s| s.to_string()).collect()
    }

    fn random_world(&self, rng: &mut ChaCha) -> World {
        let ws = Self::worlds();
        ws[rng.gen_range(0..ws.len())].clone()
    }

    fn executable(&self, world: &World) -> Vec<bool> {
        (0..SKILLS.len())
            .map(|s| !Self::outcomes(world, s).is_empty())
            .collect()
    }

    fn execute(&self, world: &World, skill: usize, rng: &mut ChaCha) -> World {
        pick(&Self::outcomes(world, skill), rng).unwrap_or_else(|| world.clone())
    }

    fn observe(&self, world: &World, rng: &mut ChaCha) -> Vec<f64> {
        self.layout.observe(world, rng)
    }

    fn transitions(&self) -> usize {
        1050
    }

    fn ground_truth(&self) -> SkillModel {
        let all: Vec<usize> = (0..SKILLS.len()).collect();
        derive_model(&self.layout, &Self::worlds(), &Self::skill_set(), &all).0
    }

    fn tasks(&self) -> Vec<TaskFile> {
        let never_b = vec!["!green_at_B".to_string(), "!green_at_B'".to_string()];
        let never_c_to_b = vec!["!c_to_b".to_string(), "!c_to_b'".to_string()];
        vec![
            self.task("base", true, &[]).finish(true),
            self.task("unreal1", true, &never_b).finish(false),
            self.task("unreal2", true, &never_c_to_b).finish(false),
            self.task("unreal3", true, &[]).finish(false),
            self.task("unreal4", false, &[]).finish(false),
        ]
    }

    fn model_change(&self, task: &str) -> ModelChange {
        match task {
            "unreal3" => ModelChange::WithoutSkill(SKILLS[C_TO_B].into()),
            "unreal4" => ModelChange::WithoutData(SKILLS[C_TO_B].into()),
            _ => ModelChange::Unchanged,
        }
    }

    fn task_model(&self, task: &str) -> SkillModel {
        match task {
            "unreal3" => self.model_without_c_to_b(),
            "unreal4" => self.model_without_c_to_b_data(),
            _ => self.ground_truth(),
        }
    }

    fn expected_repairs(&self) -> Vec<ExpectedRepair> {
        let all: Vec<usize> = (0..SKILLS.len()).collect();
        let no_data: Vec<usize> = all.iter().copied().filter(|&s| s != C_TO_B).collect();
        let note = "a new skill moving green from C to F (domains.md, paper 7.7)";
        ["unreal1", "unreal2", "unreal3", "unreal4"]
            .iter()
            .map(|t| ExpectedRepair {
                task: t.to_string(),
                note: note.into(),
                add: vec![self.c_to_f(if *t == "unreal4" { &no_data } else { &all })],
            })
            .collect()
    }
}
