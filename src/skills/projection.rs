//! A linear projection from camera images to a model's state vector, stored with a
//! model learned from images (`skills.json`'s optional `projection`): component `i` of
//! an image `x` (greyscale, row-major, one value per pixel) is
//! `(Σ_j rows[i][j] · (x_j − mean_j)) / scale[i]`. The model's state variables are the
//! components, in order, so a model that carries a projection senses images: project,
//! then ask the groundings (`SkillModel::holding`).
//!
//! This module does not know how the projection was found (`learn::ica` fills it); it
//! only checks and applies one.

use super::{ModelError, ModelErrorKind};
use serde::{Deserialize, Serialize};

/// An image-to-state projection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Projection {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The mean training image (`width · height` grey levels).
    pub mean: Vec<f64>,
    /// One row per state variable, each `width · height` long.
    pub rows: Vec<Vec<f64>>,
    /// Per state variable, the divisor (> 0) that gives the component its units.
    pub scale: Vec<f64>,
}

/// Images larger than this many pixels are refused (the projection's rows are dense).
pub const MAX_PIXELS: usize = 1 << 22;

impl Projection {
    /// Checks shape and values: `width · height` pixels (at least one, at most
    /// [`MAX_PIXELS`]), one row and one scale per state variable (`components`), rows as
    /// long as an image, every number finite and every scale positive. `path` is the
    /// projection's JSON path, for errors.
    pub fn validate(&self, components: usize, path: &str) -> Result<(), ModelError> {
        use ModelErrorKind as K;
        let err = |p: String, k: K| Err(ModelError::at(p, k));
        let pixels = self.width.saturating_mul(self.height);
        if pixels == 0 || pixels > MAX_PIXELS {
            return err(
                format!("{path}.width"),
                K::OutOfRange(format!(
                    "an image of {} x {} pixels (1 to {MAX_PIXELS} pixels are allowed)",
                    self.width, self.height
                )),
            );
        }
        if self.mean.len() != pixels {
            return err(
                format!("{path}.mean"),
                K::Dimension {
                    expected: pixels,
                    found: self.mean.len(),
                },
            );
        }
        if let Some(j) = self.mean.iter().position(|v| !v.is_finite()) {
            return err(format!("{path}.mean[{j}]"), K::NonFinite);
        }
        if self.rows.len() != components {
            return err(
                format!("{path}.rows"),
                K::Dimension {
                    expected: components,
                    found: self.rows.len(),
                },
            );
        }
        for (i, row) in self.rows.iter().enumerate() {
            if row.len() != pixels {
                return err(
                    format!("{path}.rows[{i}]"),
                    K::Dimension {
                        expected: pixels,
                        found: row.len(),
                    },
                );
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return err(format!("{path}.rows[{i}][{j}]"), K::NonFinite);
            }
        }
        if self.scale.len() != components {
            return err(
                format!("{path}.scale"),
                K::Dimension {
                    expected: components,
                    found: self.scale.len(),
                },
            );
        }
        for (i, &s) in self.scale.iter().enumerate() {
            if !s.is_finite() {
                return err(format!("{path}.scale[{i}]"), K::NonFinite);
            }
            if s <= 0.0 {
                return err(
                    format!("{path}.scale[{i}]"),
                    K::OutOfRange(format!("scale {s} is not positive")),
                );
            }
        }
        Ok(())
    }

    /// The state vector of an image given as one value per pixel.
    pub fn project(&self, image: &[f64]) -> Result<Vec<f64>, ModelError> {
        if image.len() != self.mean.len() {
            return Err(ModelError::at(
                "image",
                ModelErrorKind::Dimension {
                    expected: self.mean.len(),
                    found: image.len(),
                },
            ));
        }
        if image.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::at("image", ModelErrorKind::NonFinite));
        }
        Ok(self
            .rows
            .iter()
            .zip(&self.scale)
            .map(|(row, s)| {
                let v: f64 = row
                    .iter()
                    .zip(image.iter().zip(&self.mean))
                    .map(|(w, (x, m))| w * (x - m))
                    .sum();
                v / s
            })
            .collect())
    }

    /// The state vector of an 8-bit greyscale image of `width` × `height` pixels.
    pub fn project_gray(
        &self,
        width: usize,
        height: usize,
        pixels: &[u8],
    ) -> Result<Vec<f64>, ModelError> {
        if (width, height) != (self.width, self.height) {
            return Err(ModelError::at(
                "image",
                ModelErrorKind::OutOfRange(format!(
                    "an image of {width} x {height} pixels, the projection expects {} x {}",
                    self.width, self.height
                )),
            ));
        }
        let x: Vec<f64> = pixels.iter().map(|&p| f64::from(p)).collect();
        self.project(&x)
    }
}
