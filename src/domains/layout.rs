//! What Blocks and Vials share: objects that sit at named locations with known
//! coordinates, skills that move one object (with possibly several outcomes), noisy
//! sensing of the coordinates, and the ground-truth skill model derived from the
//! simulator's own semantics the way a perfect learner would find it (paper 3.2):
//!
//! * effect clusters: per skill, the distinct (changed variables, values after) pairs;
//! * factors: state variables modified by exactly the same clusters;
//! * symbols: per factor, the distinct values it takes after an effect that changes it,
//!   each a Gaussian with the sensor's noise as covariance (5-sd box ±5 sd);
//! * partitions: a skill's start states grouped by their symbolic outcome sets;
//! * preconditions: the smallest set of factors (the pre-mask) whose symbols separate a
//!   partition's start states from every other valid configuration, and the symbol
//!   combinations of the start states over it. A partition whose start states no symbol
//!   combination describes gets no combination (it can never run), as happens when the
//!   data that would have produced the symbol was removed (blocks' spec 4).

use super::World;
use crate::skills::{ChaCha, Factor, Grounding, Outcome, Partition, Skill, SkillModel, Symbol};
use hashbrown::HashMap;
use rand::Rng;
use std::collections::BTreeSet;

/// A named location and the coordinates an object has there (one per object axis).
#[derive(Clone, Debug)]
pub struct Location {
    /// Its name as symbols and predicates spell it.
    pub name: &'static str,
    /// The object's coordinates at this location.
    pub coords: Vec<f64>,
}

/// An object and where it can be.
#[derive(Clone, Debug)]
pub struct Object {
    /// Its name (the prefix of its state variables).
    pub name: &'static str,
    /// Its axes (`x`, `y`, `z`): state variable `<name>_<axis>`.
    pub axes: Vec<&'static str>,
    /// Its locations; a [`World`] holds an index into this list.
    pub locations: Vec<Location>,
}

/// Objects at locations, sensed with Gaussian noise.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The objects, in world order.
    pub objects: Vec<Object>,
    /// Standard deviation of the sensor noise per coordinate, in metres.
    pub noise_sd: f64,
}

/// The outcomes of a skill in a world: (probability, world after). Empty when the skill
/// is not executable there.
pub type Outcomes = Vec<(f64, World)>;

impl Layout {
    /// `<object>_<axis>` for every object and axis, in state-vector order.
    pub fn state_variables(&self) -> Vec<String> {
        self.objects
            .iter()
            .flat_map(|o| o.axes.iter().map(move |a| format!("{}_{a}", o.name)))
            .collect()
    }

    /// Every object's locations with their x and y (the object's axes `x` and `y`;
    /// objects without both are left out), for [`super::Domain::places`].
    pub fn places(&self) -> Vec<super::Place> {
        let mut out = Vec::new();
        for o in &self.objects {
            let ix = o.axes.iter().position(|a| *a == "x");
            let iy = o.axes.iter().position(|a| *a == "y");
            let (Some(ix), Some(iy)) = (ix, iy) else {
                continue;
            };
            for l in &o.locations {
                out.push(super::Place {
                    object: o.name.to_string(),
                    name: l.name.to_string(),
                    xy: [l.coords[ix], l.coords[iy]],
                });
            }
        }
        out
    }

    /// The noise-free continuous state of a world.
    pub fn coordinates(&self, w: &World) -> Vec<f64> {
        self.objects
            .iter()
            .zip(&w.at)
            .flat_map(|(o, &l)| o.locations[l as usize].coords.iter().copied())
            .collect()
    }

    /// The sensed state: coordinates plus independent Gaussian noise, redrawn beyond
    /// [`NOISE_CUTOFF`] standard deviations (a tag detector's error is bounded).
    pub fn observe(&self, w: &World, rng: &mut ChaCha) -> Vec<f64> {
        self.coordinates(w)
            .into_iter()
            .map(|c| {
                let mut z = std_normal(rng);
                while z.abs() > NOISE_CUTOFF {
                    z = std_normal(rng);
                }
                c + self.noise_sd * z
            })
            .collect()
    }

    /// The index of an object's location by name.
    pub fn location(&self, object: usize, name: &str) -> Option<u8> {
        self.objects[object]
            .locations
            .iter()
            .position(|l| l.name == name)
            .map(|i| i as u8)
    }

    /// A world from location names, one per object (panics on a wrong name: used only
    /// with the domains' own constant tables, which the tests cover).
    pub fn world(&self, names: &[&str]) -> World {
        World {
            at: names
                .iter()
                .enumerate()
                .map(|(o, n)| {
                    self.location(o, n)
                        .unwrap_or_else(|| panic!("no location {n} for object {o}"))
                })
                .collect(),
        }
    }
}

/// Sensor noise is cut at this many standard deviations. With untruncated noise about
/// one coordinate in 1.7 million lands beyond the 5-sd grounding box of its location
/// (blocks, 1,000 runs of 60 steps, seed 1: one reading matched no symbol); cut at 4
/// sd a reading always stays inside, and the sd is 0.9993 of the nominal one.
pub const NOISE_CUTOFF: f64 = 4.0;

/// A standard normal draw (Box–Muller): no distribution crate needed, and the same
/// stream on every platform.
pub fn std_normal(rng: &mut ChaCha) -> f64 {
    let u: f64 = 1.0 - rng.gen::<f64>();
    let v: f64 = rng.gen::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Picks an outcome by its probability.
pub fn pick(outcomes: &Outcomes, rng: &mut ChaCha) -> Option<World> {
    let u: f64 = rng.gen::<f64>();
    let mut acc = 0.0;
    for (p, w) in outcomes {
        acc += p;
        if u < acc {
            return Some(w.clone());
        }
    }
    outcomes.last().map(|(_, w)| w.clone())
}

/// The factors and symbols of a derived model, with the lookups the derivation needs.
pub struct Vocabulary {
    /// Per factor: its state-variable indices.
    pub factor_vars: Vec<Vec<usize>>,
    /// Per factor: the object it belongs to (all its variables are that object's).
    pub factor_object: Vec<usize>,
    /// Per factor: (value tuple, symbol index) of its symbols.
    pub factor_symbols: Vec<Vec<(Vec<f64>, usize)>>,
    /// The model's factors.
    pub factors: Vec<Factor>,
    /// The model's symbols.
    pub symbols: Vec<Symbol>,
    /// State-variable index -> (object, axis).
    var_owner: Vec<(usize, usize)>,
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

impl Vocabulary {
    /// The value of factor `f` in world `w`.
    fn value(&self, layout: &Layout, f: usize, w: &World) -> Vec<f64> {
        self.factor_vars[f]
            .iter()
            .map(|&v| {
                let (o, a) = self.var_owner[v];
                layout.objects[o].locations[w.at[o] as usize].coords[a]
            })
            .collect()
    }

    /// The symbol of factor `f` that holds in world `w`, if any.
    pub fn symbol_at(&self, layout: &Layout, f: usize, w: &World) -> Option<usize> {
        let v = self.value(layout, f, w);
        self.factor_symbols[f]
            .iter()
            .find(|(t, _)| same(t, &v))
            .map(|&(_, s)| s)
    }

    /// The symbols (one per factor, where one holds) that hold in world `w`, sorted.
    pub fn symbols_at(&self, layout: &Layout, w: &World) -> Vec<usize> {
        let mut out: Vec<usize> = (0..self.factor_vars.len())
            .filter_map(|f| self.symbol_at(layout, f, w))
            .collect();
        out.sort_unstable();
        out
    }
}

/// The skills of a domain as the derivation sees them: names and outcome function.
pub struct SkillSet<'a> {
    /// Skill names, in order.
    pub names: Vec<String>,
    /// The outcomes of skill `i` in a world.
    pub outcomes: &'a dyn Fn(&World, usize) -> Outcomes,
}

/// Derives the factors and symbols from the effects of the skills in `data` (indices
/// into `skills.names`) over all `worlds`.
pub fn derive_vocabulary(
    layout: &Layout,
    worlds: &[World],
    skills: &SkillSet<'_>,
    data: &[usize],
) -> Vocabulary {
    let coords: Vec<Vec<f64>> = worlds.iter().map(|w| layout.coordinates(w)).collect();
    let n = layout.state_variables().len();
    let var_owner: Vec<(usize, usize)> = layout
        .objects
        .iter()
        .enumerate()
        .flat_map(|(o, ob)| (0..ob.axes.len()).map(move |a| (o, a)))
        .collect();
    // Effect clusters: (skill, changed variables, their values after), as bit patterns.
    let mut clusters: HashMap<(usize, Vec<usize>, Vec<u64>), usize> = HashMap::new();
    let mut modifiers: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
    for &s in data {
        for (wi, w) in worlds.iter().enumerate() {
            for (_, post) in (skills.outcomes)(w, s) {
                let after = layout.coordinates(&post);
                let changed: Vec<usize> = (0..n)
                    .filter(|&i| (after[i] - coords[wi][i]).abs() > 1e-9)
                    .collect();
                let values = changed.iter().map(|&i| after[i].to_bits()).collect();
                let next = clusters.len();
                let id = *clusters.entry((s, changed.clone(), values)).or_insert(next);
                for i in changed {
                    modifiers[i].insert(id);
                }
            }
        }
    }
    // Factors: variables with the same modifying clusters (within one object, which
    // is always so here since a skill moves one object).
    let mut factor_vars: Vec<Vec<usize>> = Vec::new();
    for v in 0..n {
        match factor_vars
            .iter_mut()
            .find(|f| modifiers[f[0]] == modifiers[v] && var_owner[f[0]].0 == var_owner[v].0)
        {
            Some(f) => f.push(v),
            None => factor_vars.push(vec![v]),
        }
    }
    let names = layout.state_variables();
    let mut voc = Vocabulary {
        factor_object: factor_vars.iter().map(|f| var_owner[f[0]].0).collect(),
        factor_symbols: vec![Vec::new(); factor_vars.len()],
        factors: Vec::new(),
        symbols: Vec::new(),
        var_owner,
        factor_vars,
    };
    for f in 0..voc.factor_vars.len() {
        let o = voc.factor_object[f];
        let ob = &layout.objects[o];
        let whole = voc.factor_vars[f].len() == ob.axes.len();
        let axes: String = voc.factor_vars[f]
            .iter()
            .map(|&v| ob.axes[voc.var_owner[v].1])
            .collect();
        let fname = format!("{}_{axes}", ob.name);
        voc.factors.push(Factor {
            name: fname.clone(),
            variables: voc.factor_vars[f]
                .iter()
                .map(|&v| names[v].clone())
                .collect(),
        });
        // Values after an effect that changes this factor.
        let mut values: Vec<Vec<f64>> = Vec::new();
        for ((_, changed, vals), _) in clusters.iter() {
            if changed.contains(&voc.factor_vars[f][0]) {
                let t: Vec<f64> = voc.factor_vars[f]
                    .iter()
                    .map(|v| {
                        let k = changed.iter().position(|c| c == v).unwrap_or(0);
                        f64::from_bits(vals[k])
                    })
                    .collect();
                if !values.iter().any(|u| same(u, &t)) {
                    values.push(t);
                }
            }
        }
        // Symbols in location order, named by the locations that share the value.
        let mut emitted: Vec<Vec<f64>> = Vec::new();
        for loc in &ob.locations {
            let t: Vec<f64> = voc.factor_vars[f]
                .iter()
                .map(|&v| loc.coords[voc.var_owner[v].1])
                .collect();
            if !values.iter().any(|u| same(u, &t)) || emitted.iter().any(|u| same(u, &t)) {
                continue;
            }
            let sharing: Vec<&str> = ob
                .locations
                .iter()
                .filter(|l| {
                    let u: Vec<f64> = voc.factor_vars[f]
                        .iter()
                        .map(|&v| l.coords[voc.var_owner[v].1])
                        .collect();
                    same(&u, &t)
                })
                .map(|l| l.name)
                .collect();
            let name = if whole {
                format!("{}_{}", ob.name, sharing.join("_"))
            } else {
                format!("{fname}_{}", sharing.join("_"))
            };
            let d = t.len();
            let var = layout.noise_sd * layout.noise_sd;
            let covariance = (0..d)
                .map(|i| (0..d).map(|j| if i == j { var } else { 0.0 }).collect())
                .collect();
            voc.factor_symbols[f].push((t.clone(), voc.symbols.len()));
            voc.symbols.push(Symbol {
                name,
                factor: fname.clone(),
                grounding: Grounding::Gaussian {
                    mean: t.clone(),
                    covariance,
                },
                bounds: None,
            });
            emitted.push(t);
        }
    }
    voc
}

/// One outcome's symbolic effect: (True, False, stay) symbol index sets.
type Effect = (Vec<usize>, Vec<usize>, Vec<usize>);

fn effect(voc: &Vocabulary, layout: &Layout, pre: &World, post: &World) -> Effect {
    let (mut t, mut f, mut s) = (Vec::new(), Vec::new(), Vec::new());
    for fi in 0..voc.factor_vars.len() {
        let all: Vec<usize> = voc.factor_symbols[fi].iter().map(|&(_, i)| i).collect();
        if same(&voc.value(layout, fi, pre), &voc.value(layout, fi, post)) {
            s.extend(all);
        } else {
            // A value after with no symbol (its data was removed) makes every symbol of
            // the factor false and none true.
            let now = voc.symbol_at(layout, fi, post);
            t.extend(now);
            f.extend(all.into_iter().filter(|&i| Some(i) != now));
        }
    }
    t.sort_unstable();
    f.sort_unstable();
    s.sort_unstable();
    (t, f, s)
}

/// The symbol combinations over factor set `mask` of the worlds in `starts`, if they
/// describe these worlds and no other world of `worlds`.
fn combos(
    voc: &Vocabulary,
    layout: &Layout,
    mask: &[usize],
    starts: &[usize],
    worlds: &[World],
) -> Option<Vec<Vec<usize>>> {
    let project = |w: &World| -> Option<Vec<usize>> {
        mask.iter().map(|&f| voc.symbol_at(layout, f, w)).collect()
    };
    let mut out: Vec<Vec<usize>> = Vec::new();
    for &i in starts {
        let c = project(&worlds[i])?;
        if !out.contains(&c) {
            out.push(c);
        }
    }
    let separates = (0..worlds.len())
        .filter(|i| !starts.contains(i))
        .all(|i| project(&worlds[i]).is_none_or(|c| !out.contains(&c)));
    separates.then_some(out)
}

/// The smallest pre-mask (fewest factors, then lowest factor indices) whose symbols
/// separate `starts` from the other worlds; its combinations, or none if no mask does.
fn precondition(
    voc: &Vocabulary,
    layout: &Layout,
    starts: &[usize],
    worlds: &[World],
) -> Vec<Vec<usize>> {
    let n = voc.factor_vars.len();
    if n <= 16 {
        let mut masks: Vec<Vec<usize>> = (0..1u32 << n)
            .map(|m| (0..n).filter(|&f| m >> f & 1 == 1).collect())
            .collect();
        masks.sort_by(|a: &Vec<usize>, b| (a.len(), a).cmp(&(b.len(), b)));
        for mask in masks {
            if let Some(c) = combos(voc, layout, &mask, starts, worlds) {
                return c;
            }
        }
        Vec::new()
    } else {
        let all: Vec<usize> = (0..n).collect();
        combos(voc, layout, &all, starts, worlds).unwrap_or_default()
    }
}

/// The partitions of skill `s` over `voc`: its start worlds grouped by their outcome
/// sets, in order of first appearance.
pub fn derive_skill(
    voc: &Vocabulary,
    layout: &Layout,
    worlds: &[World],
    name: &str,
    outcomes: &dyn Fn(&World) -> Outcomes,
) -> Skill {
    // (outcome signature, start worlds) per partition.
    type Group = (Vec<(u64, Effect)>, Vec<usize>);
    let mut groups: Vec<Group> = Vec::new();
    for (wi, w) in worlds.iter().enumerate() {
        let outs = outcomes(w);
        if outs.is_empty() {
            continue;
        }
        let sig: Vec<(u64, Effect)> = outs
            .iter()
            .map(|(p, post)| (p.to_bits(), effect(voc, layout, w, post)))
            .collect();
        match groups.iter_mut().find(|(g, _)| *g == sig) {
            Some((_, starts)) => starts.push(wi),
            None => groups.push((sig, vec![wi])),
        }
    }
    let names =
        |ix: &[usize]| -> Vec<String> { ix.iter().map(|&i| voc.symbols[i].name.clone()).collect() };
    let partitions = groups
        .iter()
        .map(|(sig, starts)| Partition {
            precondition: precondition(voc, layout, starts, worlds)
                .iter()
                .map(|c| {
                    let mut c = c.clone();
                    c.sort_unstable();
                    names(&c)
                })
                .collect(),
            outcomes: sig
                .iter()
                .map(|(p, (t, f, s))| Outcome {
                    frequency: f64::from_bits(*p),
                    becomes_true: names(t),
                    becomes_false: names(f),
                    stay: names(s),
                })
                .collect(),
        })
        .collect();
    Skill {
        name: name.to_string(),
        partitions,
    }
}

/// The ground-truth model: vocabulary from the effects of the skills in `data`, and
/// those skills' partitions (every skill in `data`, in `skills` order).
pub fn derive_model(
    layout: &Layout,
    worlds: &[World],
    skills: &SkillSet<'_>,
    data: &[usize],
) -> (SkillModel, Vocabulary) {
    let voc = derive_vocabulary(layout, worlds, skills, data);
    let model_skills = data
        .iter()
        .map(|&s| {
            derive_skill(&voc, layout, worlds, &skills.names[s], &|w: &World| {
                (skills.outcomes)(w, s)
            })
        })
        .collect();
    let model = SkillModel {
        state_variables: layout.state_variables(),
        factors: voc.factors.clone(),
        symbols: voc.symbols.clone(),
        skills: model_skills,
        projection: None,
    };
    (model, voc)
}

/// A skill moving `object` from location `from` to `to`, executable when nothing else
/// of `sharing` (objects that can occupy the same locations) is at `to`: the move the
/// vials' skills and the expected repairs are made of.
pub fn move_outcomes(w: &World, object: usize, from: u8, to: u8, sharing: &[usize]) -> Outcomes {
    if w.at[object] != from
        || sharing
            .iter()
            .any(|&o| o != object && w.at.get(o) == Some(&to))
    {
        return Vec::new();
    }
    let mut post = w.clone();
    post.at[object] = to;
    vec![(1.0, post)]
}
