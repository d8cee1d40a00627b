//! The abstraction a task is written over: factors (groups of continuous state variables
//! that change together), symbols (each grounded to a set of states over one factor) and
//! skills (precondition sets and nondeterministic outcomes), as in the paper's section 3.
//! Stored as `skills.json` ([`SkillModel::from_json`], [`SkillModel::to_json`]);
//! [`encode`] turns a model and a task into a GR(1) [`crate::spec::Spec`] (eqs. 2–6).
//!
//! This module does not know how a model was learned: it only reads, checks and queries
//! one.

pub mod compare;
pub mod encode;
mod error;
pub mod figure;
pub mod grounding;
mod json_pos;
pub mod predicates;
pub mod projection;

pub use error::{EncodeError, ModelError, ModelErrorKind};
pub use grounding::ChaCha;
pub use predicates::{Predicate, Predicates};
pub use projection::Projection;

use hashbrown::HashMap;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A skill model: the state variables, their factors, the symbols and the skills.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillModel {
    /// Names of the continuous state variables, in the order of a state vector.
    pub state_variables: Vec<String>,
    /// The factors: disjoint groups of state variables.
    pub factors: Vec<Factor>,
    /// The symbols; each becomes an environment variable of the spec.
    pub symbols: Vec<Symbol>,
    /// The skills; each partition becomes a system variable of the spec.
    pub skills: Vec<Skill>,
    /// For a model learned from camera images: the projection from an image to the
    /// state vector (one row per state variable), so that the model senses new images
    /// as it saw the training ones. Absent for models over measured states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub projection: Option<Projection>,
}

/// A factor: state variables that always change together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Factor {
    /// Its name.
    pub name: String,
    /// Its state variables (names from [`SkillModel::state_variables`]), in the order a
    /// grounding's vectors use.
    pub variables: Vec<String>,
}

/// A symbol: a proposition grounded to a set of states over one factor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Symbol {
    /// Its name, also its variable in the spec.
    pub name: String,
    /// The factor it is grounded over.
    pub factor: String,
    /// The density fitted to the data it came from.
    pub grounding: Grounding,
    /// The grounding set G(σ) = {x : |x − μ| < 5 sd} per component. When absent it is
    /// derived from the grounding ([`Grounding::five_sd_box`]); a learner may store the
    /// box it used.
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub bounds: Option<Bounds>,
}

/// The density of a symbol over its factor's variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Grounding {
    /// A Gaussian with this mean and covariance.
    Gaussian {
        /// The mean, one entry per factor variable.
        mean: Vec<f64>,
        /// The covariance, row by row (symmetric positive definite).
        covariance: Vec<Vec<f64>>,
    },
    /// A kernel density estimate with an isotropic Gaussian kernel.
    Kde {
        /// The data points, each with one entry per factor variable.
        samples: Vec<Vec<f64>>,
        /// The kernel's standard deviation (> 0).
        bandwidth: f64,
    },
}

/// An open box `low < x < high`, per component.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower bounds (exclusive).
    pub low: Vec<f64>,
    /// Upper bounds (exclusive).
    pub high: Vec<f64>,
}

/// A skill; a skill with different effects from different preconditions is split into
/// partitions, each of which is a separate skill of the spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Skill {
    /// Its name (the spec variable when it has one partition).
    pub name: String,
    /// Its partitions (at least one).
    pub partitions: Vec<Partition>,
}

/// One partition of a skill: where it may run and what it does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Partition {
    /// σ_pre(a): symbol combinations (at most one symbol per factor each) from which the
    /// skill may run; the skill may run when all symbols of some combination hold.
    pub precondition: Vec<Vec<String>>,
    /// The possible outcomes (at least one); the environment picks one.
    pub outcomes: Vec<Outcome>,
}

/// One outcome j of a skill partition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outcome {
    /// How often it was observed, in [0, 1] (not used by the encoding, which is
    /// nondeterministic, but kept for repair and reports).
    pub frequency: f64,
    /// σ^True: symbols that become true.
    #[serde(rename = "true")]
    pub becomes_true: Vec<String>,
    /// σ^False: symbols that become false.
    #[serde(rename = "false")]
    pub becomes_false: Vec<String>,
    /// σ^stay: symbols that keep their value.
    pub stay: Vec<String>,
}

/// One system variable of the spec: a skill partition.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkillVar {
    /// Its name: the skill's name when it has one partition, else `<skill>_<k>`.
    pub name: String,
    /// Index into [`SkillModel::skills`].
    pub skill: usize,
    /// Index into that skill's partitions.
    pub partition: usize,
}

/// Maps a serde_json error to a [`ModelError`], keeping its line and column.
fn from_serde(e: serde_json::Error, text: &str) -> ModelError {
    use serde_json::error::Category;
    let msg = e.to_string();
    // serde_json appends " at line L column C"; the position is kept separately.
    let bare = match msg.rfind(" at line ") {
        Some(p) => msg[..p].to_string(),
        None => msg.clone(),
    };
    // serde_json reports column 0 at the very start of a line (e.g. an empty file).
    let pos = (e.line() > 0).then(|| (e.line(), e.column().max(1)));
    let kind = match e.classify() {
        Category::Io => ModelErrorKind::Io(bare),
        Category::Syntax | Category::Eof => {
            // serde_json has no NaN/Infinity literals and rejects numbers beyond f64: say
            // so instead of "expected value".
            if non_finite_at(text, e.line(), e.column()) || bare.contains("number out of range") {
                ModelErrorKind::NonFinite
            } else {
                ModelErrorKind::Syntax(bare)
            }
        }
        Category::Data => {
            if let Some(rest) = bare.strip_prefix("missing field `") {
                ModelErrorKind::MissingField(rest.trim_end_matches('`').to_string())
            } else {
                ModelErrorKind::WrongType(bare)
            }
        }
    };
    ModelError {
        file: None,
        path: String::new(),
        pos,
        kind,
    }
}

/// Reads a JSON file as text; bytes that are not UTF-8 are an error at their line and
/// column, as the spec readers report them.
fn read_text(path: &Path) -> Result<String, ModelError> {
    let bytes =
        std::fs::read(path).map_err(|e| ModelError::at("", ModelErrorKind::Io(e.to_string())))?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let mut err = ModelError::at("", ModelErrorKind::NotUtf8(at));
        err.pos = Some(json_pos::line_col(e.as_bytes(), at));
        err
    })
}

/// Whether a NaN/Infinity literal starts at (or just before) the 1-based position.
fn non_finite_at(text: &str, line: usize, col: usize) -> bool {
    let Some(l) = text.lines().nth(line.saturating_sub(1)) else {
        return false;
    };
    let start = col.saturating_sub(2).min(l.len());
    let rest = l.get(start..).unwrap_or("");
    let rest = rest.trim_start_matches([' ', ':', ',', '[', '-', '+']);
    rest.starts_with("NaN") || rest.starts_with("Infinity") || rest.starts_with("inf")
}

impl SkillModel {
    /// Parses and validates a model from JSON text.
    pub fn from_json(text: &str) -> Result<SkillModel, ModelError> {
        // A byte-order mark is not JSON, but editors write one; it carries no meaning.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let m: SkillModel = serde_json::from_str(text).map_err(|e| from_serde(e, text))?;
        m.validate().map_err(|mut e| {
            if e.pos.is_none() {
                e.pos = json_pos::locate(text, &e.path);
            }
            e
        })?;
        Ok(m)
    }

    /// Reads, parses and validates `skills.json`; errors name the file.
    pub fn read_file(path: &Path) -> Result<SkillModel, ModelError> {
        let name = path.display().to_string();
        let with_file = |mut e: ModelError| {
            e.file = Some(name.clone());
            e
        };
        let text = read_text(path).map_err(with_file)?;
        SkillModel::from_json(&text).map_err(with_file)
    }

    /// Pretty JSON, the `skills.json` format.
    pub fn to_json(&self) -> String {
        // Serializing plain structs of strings and finite floats cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The state vector of a camera image (8-bit greyscale, row-major) through the
    /// model's [`Projection`]; an error when the model has none or the size differs.
    pub fn sense_image(
        &self,
        width: usize,
        height: usize,
        pixels: &[u8],
    ) -> Result<Vec<f64>, ModelError> {
        match &self.projection {
            Some(p) => p.project_gray(width, height, pixels),
            None => Err(ModelError::at(
                "projection",
                ModelErrorKind::OutOfRange(
                    "the model has no image projection (it was not learned from images)".into(),
                ),
            )),
        }
    }

    /// The index of a factor by name.
    pub fn factor_index(&self, name: &str) -> Option<usize> {
        self.factors.iter().position(|f| f.name == name)
    }

    /// The index of a symbol by name.
    pub fn symbol_index(&self, name: &str) -> Option<usize> {
        self.symbols.iter().position(|s| s.name == name)
    }

    /// The spec's system variables: one per skill partition, in model order.
    pub fn skill_vars(&self) -> Vec<SkillVar> {
        let mut out = Vec::new();
        for (i, s) in self.skills.iter().enumerate() {
            for k in 0..s.partitions.len() {
                let name = if s.partitions.len() == 1 {
                    s.name.clone()
                } else {
                    format!("{}_{k}", s.name)
                };
                out.push(SkillVar {
                    name,
                    skill: i,
                    partition: k,
                });
            }
        }
        out
    }

    /// The indices of the symbols grounded over factor `f`.
    pub fn symbols_of(&self, f: usize) -> Vec<usize> {
        let name = &self.factors[f].name;
        (0..self.symbols.len())
            .filter(|&i| &self.symbols[i].factor == name)
            .collect()
    }

    /// Checks everything serde cannot: names resolve and are unique, dimensions match,
    /// numbers are finite, covariances are positive definite, combinations and outcomes
    /// are consistent.
    pub fn validate(&self) -> Result<(), ModelError> {
        use ModelErrorKind as K;
        let err = |p: String, k: K| Err(ModelError::at(p, k));
        let vars = self.skill_vars();
        // Every name that becomes a spec variable shares one name space.
        let mut spec_names: HashMap<&str, ()> = HashMap::new();
        let mut state: HashMap<&str, ()> = HashMap::new();
        for (i, v) in self.state_variables.iter().enumerate() {
            if state.insert(v, ()).is_some() {
                return err(format!("state_variables[{i}]"), K::Duplicate(v.clone()));
            }
        }
        if let Some(p) = &self.projection {
            p.validate(self.state_variables.len(), "projection")?;
        }
        let mut used: HashMap<&str, ()> = HashMap::new();
        let mut factors: HashMap<&str, usize> = HashMap::new();
        for (i, f) in self.factors.iter().enumerate() {
            if factors.insert(&f.name, i).is_some() {
                return err(format!("factors[{i}].name"), K::Duplicate(f.name.clone()));
            }
            if f.variables.is_empty() {
                return err(
                    format!("factors[{i}].variables"),
                    K::OutOfRange("a factor needs at least one state variable".into()),
                );
            }
            for (j, v) in f.variables.iter().enumerate() {
                let p = format!("factors[{i}].variables[{j}]");
                if !state.contains_key(v.as_str()) {
                    return err(p, K::UnknownStateVariable(v.clone()));
                }
                if used.insert(v, ()).is_some() {
                    // Factors partition the state: a variable in two factors is a mistake.
                    return err(p, K::Duplicate(v.clone()));
                }
            }
        }
        let mut symbols: HashMap<&str, usize> = HashMap::new();
        for (i, s) in self.symbols.iter().enumerate() {
            let p = format!("symbols[{i}]");
            check_name(&s.name, &format!("{p}.name"))?;
            if symbols.insert(&s.name, i).is_some() || spec_names.insert(&s.name, ()).is_some() {
                return err(format!("{p}.name"), K::Duplicate(s.name.clone()));
            }
            let Some(&f) = factors.get(s.factor.as_str()) else {
                return err(format!("{p}.factor"), K::UnknownFactor(s.factor.clone()));
            };
            let d = self.factors[f].variables.len();
            grounding::validate(&s.grounding, d, &format!("{p}.grounding"))?;
            match &s.bounds {
                Some(b) => grounding::validate_bounds(b, d, &format!("{p}.box"))?,
                None => {
                    grounding::check_width(&s.grounding.five_sd_box(), &format!("{p}.grounding"))?
                }
            }
        }
        let mut skills: HashMap<&str, ()> = HashMap::new();
        for (i, s) in self.skills.iter().enumerate() {
            let p = format!("skills[{i}]");
            if skills.insert(&s.name, ()).is_some() {
                return err(format!("{p}.name"), K::Duplicate(s.name.clone()));
            }
            if s.partitions.is_empty() {
                return err(
                    format!("{p}.partitions"),
                    K::OutOfRange("a skill needs at least one partition".into()),
                );
            }
            for (k, part) in s.partitions.iter().enumerate() {
                let pp = format!("{p}.partitions[{k}]");
                for (c, combo) in part.precondition.iter().enumerate() {
                    let mut per_factor: HashMap<&str, &str> = HashMap::new();
                    for (j, name) in combo.iter().enumerate() {
                        let q = format!("{pp}.precondition[{c}][{j}]");
                        let Some(&si) = symbols.get(name.as_str()) else {
                            return err(q, K::UnknownSymbol(name.clone()));
                        };
                        let fac = self.symbols[si].factor.as_str();
                        if let Some(other) = per_factor.insert(fac, name) {
                            return err(
                                q,
                                K::Conflict(format!(
                                    "`{other}` and `{name}` are both over factor `{fac}`, which allows one symbol at a time"
                                )),
                            );
                        }
                    }
                }
                if part.outcomes.is_empty() {
                    return err(
                        format!("{pp}.outcomes"),
                        K::OutOfRange("a partition needs at least one outcome".into()),
                    );
                }
                for (j, o) in part.outcomes.iter().enumerate() {
                    let q = format!("{pp}.outcomes[{j}]");
                    if !o.frequency.is_finite() {
                        return err(format!("{q}.frequency"), K::NonFinite);
                    }
                    if !(0.0..=1.0).contains(&o.frequency) {
                        return err(
                            format!("{q}.frequency"),
                            K::OutOfRange(format!("frequency {} is not in [0, 1]", o.frequency)),
                        );
                    }
                    let mut seen: HashMap<&str, &str> = HashMap::new();
                    for (set, names) in [
                        ("true", &o.becomes_true),
                        ("false", &o.becomes_false),
                        ("stay", &o.stay),
                    ] {
                        for (n, name) in names.iter().enumerate() {
                            let r = format!("{q}.{set}[{n}]");
                            if !symbols.contains_key(name.as_str()) {
                                return err(r, K::UnknownSymbol(name.clone()));
                            }
                            if let Some(prev) = seen.insert(name, set) {
                                return err(
                                    r,
                                    K::Conflict(format!(
                                        "`{name}` is in both the `{prev}` and the `{set}` set"
                                    )),
                                );
                            }
                        }
                    }
                }
            }
        }
        for v in &vars {
            check_name(&v.name, &format!("skills[{}].name", v.skill))?;
            if spec_names.insert(&v.name, ()).is_some() {
                return err(
                    format!("skills[{}].name", v.skill),
                    K::Duplicate(v.name.clone()),
                );
            }
        }
        Ok(())
    }
}

/// Symbols and skills become spec variables, so their names must be writable as such.
fn check_name(name: &str, path: &str) -> Result<(), ModelError> {
    if crate::spec::structured::is_infix_name(name) && !name.contains('@') {
        Ok(())
    } else {
        Err(ModelError::at(
            path,
            ModelErrorKind::BadName(
                name.to_string(),
                "names start with a letter, '_' or '.' and continue with letters, digits, '_' or '.' (no keywords)".into(),
            ),
        ))
    }
}

#[cfg(test)]
mod tests;
