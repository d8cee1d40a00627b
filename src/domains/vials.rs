//! Kinova Vials (`domains.md`): three vials (green, red, yellow) in six regions, at
//! most one vial per region, sensed as x, y each with 4 mm noise; 48 reliable skills
//! moving a vial between a yellow region and a white one (both ways), executable when
//! the vial is at the start and the destination is empty.
//!
//! Regions (world indices): 0 top_left, 1 top_right, 2 right_top, 3 right_bottom (the
//! yellow "top" and "right" racks), 4 rack_left, 5 rack_right (the white rack).

use super::layout::{
    derive_model, derive_skill, move_outcomes, Layout, Location, Object, Outcomes, SkillSet,
};
use super::tasks::{one_moves, Pred, TaskText};
use super::{Domain, ExpectedRepair, TaskFile, World};
use crate::skills::predicates::Unmatched;
use crate::skills::{ChaCha, Skill, SkillModel};
use rand::Rng;

const VIALS: [&str; 3] = ["green", "red", "yellow"];
const REGIONS: [(&str, [f64; 2]); 6] = [
    ("top_left", [0.30, 0.60]),
    ("top_right", [0.50, 0.60]),
    ("right_top", [0.70, 0.45]),
    ("right_bottom", [0.70, 0.25]),
    ("rack_left", [0.35, 0.35]),
    ("rack_right", [0.45, 0.35]),
];
const YELLOW_REGIONS: [u8; 4] = [0, 1, 2, 3];
const WHITE_REGIONS: [u8; 2] = [4, 5];
const GREEN: usize = 0;
const RED: usize = 1;

/// The Kinova Vials simulator.
#[derive(Clone, Debug)]
pub struct Vials {
    layout: Layout,
    /// Per skill: (vial, from, to).
    moves: Vec<(usize, u8, u8)>,
}

impl Default for Vials {
    fn default() -> Self {
        Self::new()
    }
}

fn region(r: u8) -> &'static str {
    REGIONS[r as usize].0
}

impl Vials {
    /// The domain with the coordinates of `domains.md`.
    pub fn new() -> Vials {
        let locations = || {
            REGIONS
                .iter()
                .map(|(name, c)| Location {
                    name,
                    coords: c.to_vec(),
                })
                .collect()
        };
        let objects = VIALS
            .iter()
            .map(|name| Object {
                name,
                axes: vec!["x", "y"],
                locations: locations(),
            })
            .collect();
        let mut moves = Vec::new();
        for v in 0..VIALS.len() {
            for y in YELLOW_REGIONS {
                for w in WHITE_REGIONS {
                    moves.push((v, y, w));
                    moves.push((v, w, y));
                }
            }
        }
        Vials {
            layout: Layout {
                objects,
                noise_sd: 0.004,
            },
            moves,
        }
    }

    /// The objects, locations and noise.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Every valid configuration: three distinct regions. 120 worlds.
    pub fn worlds() -> Vec<World> {
        let mut out = Vec::new();
        for g in 0..6u8 {
            for r in 0..6u8 {
                for y in 0..6u8 {
                    if g != r && g != y && r != y {
                        out.push(World { at: vec![g, r, y] });
                    }
                }
            }
        }
        out
    }

    fn skill_name(&self, (v, from, to): (usize, u8, u8)) -> String {
        format!("{}_{}_to_{}", VIALS[v], region(from), region(to))
    }

    fn outcomes(&self, w: &World, s: usize) -> Outcomes {
        let (v, from, to) = self.moves[s];
        move_outcomes(w, v, from, to, &[0, 1, 2])
    }

    fn model_and_repair(&self, extra: &[(usize, u8, u8)]) -> (SkillModel, Vec<Skill>) {
        let f = |w: &World, s: usize| self.outcomes(w, s);
        let set = SkillSet {
            names: self.moves.iter().map(|&m| self.skill_name(m)).collect(),
            outcomes: &f,
        };
        let worlds = Self::worlds();
        let all: Vec<usize> = (0..self.moves.len()).collect();
        let (model, voc) = derive_model(&self.layout, &worlds, &set, &all);
        let add = extra
            .iter()
            .map(|&m| {
                derive_skill(
                    &voc,
                    &self.layout,
                    &worlds,
                    &self.skill_name(m),
                    &|w: &World| move_outcomes(w, m.0, m.1, m.2, &[0, 1, 2]),
                )
            })
            .collect();
        (model, add)
    }

    /// The task's name for vial `v` in region `r`: a predicate grounded by the region's
    /// centre, so that the tasks encode on a learned model as on the ground truth.
    fn sym(&self, v: usize, r: u8) -> String {
        format!("{}_at_{}", VIALS[v], region(r))
    }

    /// The location predicates of every vial (example: the region's centre).
    fn predicates(&self) -> Vec<Pred> {
        let mut out = Vec::new();
        for (v, ob) in self.layout.objects.iter().enumerate() {
            for (r, l) in ob.locations.iter().enumerate() {
                out.push(Pred {
                    name: self.sym(v, r as u8),
                    variables: ob.axes.iter().map(|a| format!("{}_{a}", ob.name)).collect(),
                    example: l.coords.clone(),
                    unmatched: Unmatched::Error,
                });
            }
        }
        out
    }

    /// Red and green never in the same yellow rack (eq. 16): the pairs of regions.
    const SAME_RACK: [(u8, u8); 4] = [(0, 1), (1, 0), (2, 3), (3, 2)];

    fn forbid(&self, pairs: &[(usize, u8, usize, u8)]) -> Vec<String> {
        let mut out = Vec::new();
        for prime in ["", "'"] {
            for &(a, ra, b, rb) in pairs {
                out.push(format!(
                    "!({}{prime} & {}{prime})",
                    self.sym(a, ra),
                    self.sym(b, rb)
                ));
            }
        }
        out
    }

    fn task(&self, name: &str, unreal: bool) -> TaskText {
        let mut t = TaskText::new(name, self.predicates());
        t.inputs.push("React".into());
        // Every valid start that the strictest task (spec 6) allows, so that no task is
        // lost in its first state.
        let starts: Vec<String> = Self::worlds()
            .iter()
            .filter(|w| {
                let (g, r) = (w.at[GREEN], w.at[RED]);
                let both_white = g >= 4 && r >= 4;
                !(Self::SAME_RACK.contains(&(g, r)) || both_white)
            })
            .map(|w| {
                let s: Vec<String> = (0..3).map(|v| self.sym(v, w.at[v])).collect();
                format!("({})", s.join(" & "))
            })
            .collect();
        t.env_init.push(starts.join(" | "));
        let rack: Vec<(usize, u8, usize, u8)> = Self::SAME_RACK
            .iter()
            .map(|&(g, r)| (GREEN, g, RED, r))
            .collect();
        t.sys_trans.extend(self.forbid(&rack));
        if unreal {
            // Eq. 17: not both in the white rack.
            t.sys_trans
                .extend(self.forbid(&[(GREEN, 4, RED, 5), (GREEN, 5, RED, 4)]));
            // Eq. 18: no two vials in one region.
            let mut pairs = Vec::new();
            for r in 0..6u8 {
                for a in 0..3 {
                    for b in a + 1..3 {
                        pairs.push((a, r, b, r));
                    }
                }
            }
            t.sys_trans.extend(self.forbid(&pairs));
            // Eq. 19: one vial moves at a time.
            let groups: Vec<Vec<String>> = (0..3)
                .map(|v| (0..6u8).map(|r| self.sym(v, r)).collect())
                .collect();
            t.sys_trans.extend(one_moves(&groups));
        }
        // React: green right_bottom, red top_left, yellow top_right; else green
        // top_left, red right_bottom, yellow right_top.
        let goal = |at: [u8; 3]| -> String {
            let s: Vec<String> = (0..3).map(|v| self.sym(v, at[v])).collect();
            format!("({})", s.join(" & "))
        };
        t.sys_liveness.push(format!("React -> {}", goal([3, 0, 1])));
        t.sys_liveness
            .push(format!("!React -> {}", goal([0, 3, 2])));
        t
    }
}

impl Domain for Vials {
    fn name(&self) -> &'static str {
        "vials"
    }

    fn state_variables(&self) -> Vec<String> {
        self.layout.state_variables()
    }

    fn places(&self) -> Vec<super::Place> {
        self.layout.places()
    }

    fn skills(&self) -> Vec<String> {
        self.moves.iter().map(|&m| self.skill_name(m)).collect()
    }

    fn random_world(&self, rng: &mut ChaCha) -> World {
        let ws = Self::worlds();
        ws[rng.gen_range(0..ws.len())].clone()
    }

    fn executable(&self, world: &World) -> Vec<bool> {
        (0..self.moves.len())
            .map(|s| !self.outcomes(world, s).is_empty())
            .collect()
    }

    fn execute(&self, world: &World, skill: usize, _rng: &mut ChaCha) -> World {
        // Reliable: the one outcome, or nothing if the caller ignored the oracle.
        self.outcomes(world, skill)
            .pop()
            .map_or_else(|| world.clone(), |(_, w)| w)
    }

    fn observe(&self, world: &World, rng: &mut ChaCha) -> Vec<f64> {
        self.layout.observe(world, rng)
    }

    fn transitions(&self) -> usize {
        860
    }

    fn ground_truth(&self) -> SkillModel {
        self.model_and_repair(&[]).0
    }

    fn tasks(&self) -> Vec<TaskFile> {
        vec![
            self.task("base", false).finish(true),
            self.task("unreal6", true).finish(false),
        ]
    }

    fn expected_repairs(&self) -> Vec<ExpectedRepair> {
        // Green directly between right_bottom and top_left, both ways (paper 7.7).
        let add = self.model_and_repair(&[(GREEN, 3, 0), (GREEN, 0, 3)]).1;
        vec![ExpectedRepair {
            task: "unreal6".into(),
            note: "two new skills moving green directly between right_bottom and top_left, both ways (domains.md, paper 7.7)".into(),
            add,
        }]
    }
}
