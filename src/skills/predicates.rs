//! Task predicates grounded by example states (`predicates.json`): a predicate such as
//! `green_at_B`, "the green block's x, y, z is near (0.70, −0.15, 0)", names some state
//! variables and one or more example values for them. It stands for the learned symbols
//! whose grounding sets contain an example: per example, for every factor the predicate's
//! variables touch, one of the symbols of that factor whose box contains the example's
//! values (compared on the variables given); the examples are alternatives.
//!
//! A model that senses camera images (one with a `projection`) cannot read example
//! values of named state variables: its state is what the projection makes of an image.
//! For it a predicate gives example *images* (`images`: PNG files, relative to the
//! predicates file's folder): each image is projected through the model's projection
//! and stands for, per factor, the symbols whose box contains its components; the
//! images are alternatives like the value examples. A predicate may carry both kinds,
//! so that one task file serves a model over measured states and one learned from
//! images. Images are decoded by the caller ([`Predicates::load_images`]): this module
//! knows no image format.
//!
//! A factor none of whose symbols contains an example is an error by default (the
//! example is probably wrong). With `"unmatched": "none"` it means that no symbol of that
//! factor holds, which is what sensing that state would give: a start state such as
//! "green at F" on a model that learned no symbol for green's height on the table.

use super::{ModelError, ModelErrorKind, SkillModel};
use crate::logic::{FormulaArena, NodeId, VarId};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A named predicate grounded by example states.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Predicate {
    /// Its name, as the task uses it.
    pub name: String,
    /// The state variables the examples give values for.
    pub variables: Vec<String>,
    /// Example values (one entry per variable each); any of them makes the predicate hold.
    pub examples: Vec<Vec<f64>>,
    /// What a factor none of whose symbols contains an example means.
    #[serde(default, skip_serializing_if = "Unmatched::is_error")]
    pub unmatched: Unmatched,
    /// Example camera images (file names relative to the predicates file's folder), for
    /// models that sense images; any of them makes the predicate hold.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub images: Vec<String>,
    /// The decoded `images`, in order ([`Predicates::load_images`]).
    #[serde(skip)]
    pub loaded: Vec<ExampleImage>,
}

/// A decoded example image: 8-bit greyscale, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExampleImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width · height` grey levels.
    pub pixels: Vec<u8>,
}

/// What a factor none of whose symbols contains a predicate's example means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unmatched {
    /// An error: the example names a value the model has no symbol for.
    #[default]
    Error,
    /// No symbol of that factor holds.
    None,
}

impl Unmatched {
    fn is_error(&self) -> bool {
        *self == Unmatched::Error
    }
}

/// One factor's part of a grounded example.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Term {
    /// One of these symbols (indices) holds: those containing the example.
    OneOf(Vec<usize>),
    /// None of these symbols (all of the factor's) holds.
    NoneOf(Vec<usize>),
}

/// The contents of `predicates.json`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Predicates {
    /// The predicates.
    pub predicates: Vec<Predicate>,
    /// The file and text it was read from, so that errors found later (when the
    /// predicates are grounded against a model) can name a line and column.
    #[serde(skip)]
    source: Option<(String, String)>,
}

impl Predicates {
    /// A set of predicates made in memory (not read from a file).
    pub fn new(predicates: Vec<Predicate>) -> Predicates {
        Predicates {
            predicates,
            source: None,
        }
    }

    /// Parses `predicates.json` text (checked against a model by [`ground`]).
    pub fn from_json(text: &str) -> Result<Predicates, ModelError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        serde_json::from_str(text).map_err(|e| super::from_serde(e, text))
    }

    /// Reads `predicates.json`; errors name the file.
    pub fn read_file(path: &Path) -> Result<Predicates, ModelError> {
        let name = path.display().to_string();
        let with_file = |mut e: ModelError| {
            e.file = Some(name.clone());
            e
        };
        let text = super::read_text(path).map_err(with_file)?;
        let mut p = Predicates::from_json(&text).map_err(with_file)?;
        p.source = Some((name, text));
        Ok(p)
    }

    /// The folder image names are relative to: the predicates file's, when read from
    /// one.
    pub fn folder(&self) -> Option<std::path::PathBuf> {
        self.source.as_ref().map(|(f, _)| {
            Path::new(f)
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default()
        })
    }

    /// Decodes every predicate's example images with `load` (given the name as written,
    /// it returns the image or why not). A name must be a relative path inside the
    /// folder (no `..`, not absolute); errors name the image's place in the file.
    pub fn load_images(
        &mut self,
        load: &mut dyn FnMut(&str) -> Result<ExampleImage, String>,
    ) -> Result<(), ModelError> {
        for i in 0..self.predicates.len() {
            let mut loaded = Vec::new();
            for (k, name) in self.predicates[i].images.iter().enumerate() {
                let path = format!("predicates[{i}].images[{k}]");
                let rel = Path::new(name);
                let inside = !name.is_empty()
                    && !rel.is_absolute()
                    && rel
                        .components()
                        .all(|c| matches!(c, std::path::Component::Normal(_)));
                if !inside {
                    return Err(self.place(ModelError::at(
                        path,
                        ModelErrorKind::OutOfRange(format!(
                            "image `{name}` is not a relative path inside the predicates' folder"
                        )),
                    )));
                }
                let im = load(name).map_err(|why| {
                    self.place(ModelError::at(
                        path.clone(),
                        ModelErrorKind::Io(format!("image `{name}`: {why}")),
                    ))
                })?;
                if im.width.saturating_mul(im.height) != im.pixels.len() {
                    return Err(self.place(ModelError::at(
                        path,
                        ModelErrorKind::Dimension {
                            expected: im.width.saturating_mul(im.height),
                            found: im.pixels.len(),
                        },
                    )));
                }
                loaded.push(im);
            }
            self.predicates[i].loaded = loaded;
        }
        Ok(())
    }

    /// Places an error about these predicates (a path `predicates[..]...`) in the file
    /// they were read from: its name, line and column.
    pub fn place(&self, mut e: ModelError) -> ModelError {
        if let Some((file, text)) = &self.source {
            if e.path.starts_with("predicates[") {
                e.file = Some(file.clone());
                if e.pos.is_none() {
                    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
                    e.pos = super::json_pos::locate(text, &e.path);
                }
            }
        }
        e
    }
}

/// A predicate mapped to symbols: per example, per touched factor, the symbols (indices)
/// that contain it (or, for an unmatched factor, that none of its symbols holds). Holds
/// when for some example every factor's term holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroundedPredicate {
    /// The predicate's name.
    pub name: String,
    /// example → factor → term.
    pub alternatives: Vec<Vec<Term>>,
}

impl GroundedPredicate {
    /// The predicate as a formula over the symbols, whose variables are `sym_var[i]` for
    /// symbol `i`, current or next copy.
    pub fn formula(&self, arena: &mut FormulaArena, sym_var: &[VarId], primed: bool) -> NodeId {
        let alts: Vec<NodeId> = self
            .alternatives
            .iter()
            .map(|factors| {
                let conj: Vec<NodeId> = factors
                    .iter()
                    .map(|term| match term {
                        Term::OneOf(syms) => {
                            let lits: Vec<NodeId> = syms
                                .iter()
                                .map(|&s| arena.var(sym_var[s], primed))
                                .collect();
                            arena.or(lits)
                        }
                        Term::NoneOf(syms) => {
                            let lits: Vec<NodeId> = syms
                                .iter()
                                .map(|&s| arena.var(sym_var[s], primed))
                                .collect();
                            let any = arena.or(lits);
                            arena.not(any)
                        }
                    })
                    .collect();
                arena.and(conj)
            })
            .collect();
        arena.or(alts)
    }
}

/// Maps predicate `p` (at `path`, e.g. `predicates[0]`, for errors) to the symbols of a
/// validated `model`.
pub fn ground(
    model: &SkillModel,
    p: &Predicate,
    path: &str,
) -> Result<GroundedPredicate, ModelError> {
    if model.projection.is_some() {
        return ground_images(model, p, path);
    }
    if p.examples.is_empty() && !p.images.is_empty() {
        return Err(ModelError::at(
            format!("{path}.examples"),
            ModelErrorKind::OutOfRange(
                "the model reads measured states, and this predicate has only example images"
                    .into(),
            ),
        ));
    }
    for (i, v) in p.variables.iter().enumerate() {
        if !model.state_variables.contains(v) {
            return Err(ModelError::at(
                format!("{path}.variables[{i}]"),
                ModelErrorKind::UnknownStateVariable(v.clone()),
            ));
        }
    }
    if p.examples.is_empty() {
        return Err(ModelError::at(
            format!("{path}.examples"),
            ModelErrorKind::OutOfRange("a predicate needs at least one example".into()),
        ));
    }
    let mut alternatives: Vec<Vec<Term>> = Vec::new();
    for (k, ex) in p.examples.iter().enumerate() {
        let q = format!("{path}.examples[{k}]");
        if ex.len() != p.variables.len() {
            return Err(ModelError::at(
                q,
                ModelErrorKind::Dimension {
                    expected: p.variables.len(),
                    found: ex.len(),
                },
            ));
        }
        if let Some(i) = ex.iter().position(|x| !x.is_finite()) {
            return Err(ModelError::at(
                format!("{q}[{i}]"),
                ModelErrorKind::NonFinite,
            ));
        }
        let mut per_factor = Vec::new();
        for (f, factor) in model.factors.iter().enumerate() {
            // The components of this factor that the example gives: (factor position,
            // example value).
            let given: Vec<(usize, f64)> = factor
                .variables
                .iter()
                .enumerate()
                .filter_map(|(j, v)| p.variables.iter().position(|w| w == v).map(|i| (j, ex[i])))
                .collect();
            if given.is_empty() {
                continue;
            }
            let syms: Vec<usize> = model
                .symbols_of(f)
                .into_iter()
                .filter(|&s| {
                    let b = model.bounds(s);
                    given.iter().all(|&(j, x)| b.low[j] < x && x < b.high[j])
                })
                .collect();
            if syms.is_empty() && p.unmatched == Unmatched::None {
                per_factor.push(Term::NoneOf(model.symbols_of(f)));
                continue;
            }
            if syms.is_empty() {
                return Err(ModelError::at(
                    q,
                    ModelErrorKind::Ungrounded(format!(
                        "no symbol of factor `{}` contains this example",
                        factor.name
                    )),
                ));
            }
            per_factor.push(Term::OneOf(syms));
        }
        if !alternatives.contains(&per_factor) {
            alternatives.push(per_factor);
        }
    }
    Ok(GroundedPredicate {
        name: p.name.clone(),
        alternatives,
    })
}

/// The term of factor `f` for a state `x` over all of the model's state variables: the
/// symbols whose box contains it, or per `unmatched`.
fn term_of(
    model: &SkillModel,
    f: usize,
    x: &[f64],
    unmatched: Unmatched,
    path: &str,
) -> Result<Term, ModelError> {
    let idx: Vec<usize> = model.factors[f]
        .variables
        .iter()
        .filter_map(|v| model.state_variables.iter().position(|w| w == v))
        .collect();
    let syms: Vec<usize> = model
        .symbols_of(f)
        .into_iter()
        .filter(|&s| {
            let b = model.bounds(s);
            idx.iter()
                .enumerate()
                .all(|(j, &i)| b.low[j] < x[i] && x[i] < b.high[j])
        })
        .collect();
    if !syms.is_empty() {
        return Ok(Term::OneOf(syms));
    }
    match unmatched {
        Unmatched::None => Ok(Term::NoneOf(model.symbols_of(f))),
        Unmatched::Error => Err(ModelError::at(
            path,
            ModelErrorKind::Ungrounded(format!(
                "no symbol of factor `{}` contains this example",
                model.factors[f].name
            )),
        )),
    }
}

/// [`ground`] for a model that senses images: each example image projected, every
/// factor's term taken from its components.
fn ground_images(
    model: &SkillModel,
    p: &Predicate,
    path: &str,
) -> Result<GroundedPredicate, ModelError> {
    if p.images.is_empty() {
        return Err(ModelError::at(
            format!("{path}.images"),
            ModelErrorKind::OutOfRange(
                "the model senses camera images; the predicate needs example images".into(),
            ),
        ));
    }
    if p.loaded.len() != p.images.len() {
        return Err(ModelError::at(
            format!("{path}.images"),
            ModelErrorKind::OutOfRange("the example images were not loaded".into()),
        ));
    }
    let mut alternatives: Vec<Vec<Term>> = Vec::new();
    for (k, im) in p.loaded.iter().enumerate() {
        let q = format!("{path}.images[{k}]");
        let x = model
            .sense_image(im.width, im.height, &im.pixels)
            .map_err(|e| ModelError::at(q.clone(), e.kind))?;
        let per_factor = (0..model.factors.len())
            .map(|f| term_of(model, f, &x, p.unmatched, &q))
            .collect::<Result<Vec<_>, _>>()?;
        if !alternatives.contains(&per_factor) {
            alternatives.push(per_factor);
        }
    }
    Ok(GroundedPredicate {
        name: p.name.clone(),
        alternatives,
    })
}
