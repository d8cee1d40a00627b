//! Step 8: images. Greyscale images, flattened to vectors, are reduced by FastICA
//! (linfa-ica) to a few independent components; the learner then runs on those. The
//! projection (mean image, unmixing rows, per-component scale) is kept as plain data so
//! that a new image is sensed exactly as the training images were.

use super::{LearnError, Row, Transitions};
use linfa::dataset::DatasetBase;
use linfa::traits::{Fit, Predict};
use linfa_ica::fast_ica::FastIca;
use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// The number of components the paper keeps (section 7.3).
pub const PAPER_COMPONENTS: usize = 5;

/// Unit vectors are pushed through the fitted model this many at a time to read its
/// linear map back (bounds the temporary matrix to this many image-sized rows).
const READ_BATCH: usize = 256;

/// A fitted ICA projection: `component_i(x) = (Σ_j rows[i][j] (x_j − mean_j)) / scale_i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IcaProjection {
    /// The mean training image.
    pub mean: Vec<f64>,
    /// One unmixing row per component, each as long as an image.
    pub rows: Vec<Vec<f64>>,
    /// Per component, its sd over the training images, so components have unit
    /// variance there (tolerances and DBSCAN radii then read in those units).
    pub scale: Vec<f64>,
}

impl IcaProjection {
    /// Fits `components` independent components to the images (each a flattened
    /// greyscale vector of one length). Deterministic given `seed`.
    pub fn fit(
        images: &[Vec<f64>],
        components: usize,
        seed: u64,
    ) -> Result<IcaProjection, LearnError> {
        let d = images.first().map_or(0, Vec::len);
        if images.is_empty() || d == 0 {
            return Err(LearnError::Input("no images to reduce".into()));
        }
        if let Some(i) = images.iter().position(|im| im.len() != d) {
            return Err(LearnError::Row {
                row: i,
                message: format!("image of {} values, expected {d}", images[i].len()),
            });
        }
        if images.iter().flatten().any(|v| !v.is_finite()) {
            return Err(LearnError::Input("an image value is not finite".into()));
        }
        if components == 0 || components > images.len().min(d) {
            return Err(LearnError::Input(format!(
                "{components} components asked of {} images of {d} values",
                images.len()
            )));
        }
        let x = Array2::from_shape_fn((images.len(), d), |(i, j)| images[i][j]);
        let params = FastIca::params()
            .ncomponents(components)
            .random_state(seed as usize);
        let model = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            params.fit(&DatasetBase::from(x.clone()))
        }))
        .map_err(|_| LearnError::Numerical {
            stage: "ICA",
            message: "the ICA library panicked".into(),
        })?
        .map_err(|e| LearnError::Numerical {
            stage: "ICA",
            message: e.to_string(),
        })?;
        let mean: Vec<f64> = (0..d)
            .map(|j| images.iter().map(|im| im[j]).sum::<f64>() / images.len() as f64)
            .collect();
        // linfa keeps its unmixing matrix private; its map is linear in x − mean, so
        // predicting mean + e_j reads back column j.
        let mut rows = vec![vec![0.0; d]; components];
        let mut start = 0;
        while start < d {
            let end = (start + READ_BATCH).min(d);
            let mut probe = Array2::from_shape_fn((end - start, d), |(_, j)| mean[j]);
            for k in start..end {
                probe[(k - start, k)] += 1.0;
            }
            let out: Array2<f64> = model.predict(&probe);
            for k in start..end {
                for (c, row) in rows.iter_mut().enumerate() {
                    row[k] = out[(k - start, c)];
                }
            }
            start = end;
        }
        let mut p = IcaProjection {
            mean,
            rows,
            scale: vec![1.0; components],
        };
        let raw: Vec<Vec<f64>> = images.iter().map(|im| p.raw(im)).collect();
        for c in 0..components {
            let m = raw.iter().map(|v| v[c]).sum::<f64>() / raw.len() as f64;
            let var = raw.iter().map(|v| (v[c] - m).powi(2)).sum::<f64>() / raw.len() as f64;
            p.scale[c] = if var.sqrt() > 0.0 { var.sqrt() } else { 1.0 };
        }
        Ok(p)
    }

    fn raw(&self, image: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|row| {
                row.iter()
                    .zip(image.iter().zip(&self.mean))
                    .map(|(w, (x, m))| w * (x - m))
                    .sum()
            })
            .collect()
    }

    /// The components of one image (of the training images' length).
    pub fn project(&self, image: &[f64]) -> Result<Vec<f64>, LearnError> {
        if image.len() != self.mean.len() {
            return Err(LearnError::Input(format!(
                "image of {} values, the projection expects {}",
                image.len(),
                self.mean.len()
            )));
        }
        Ok(self
            .raw(image)
            .iter()
            .zip(&self.scale)
            .map(|(v, s)| v / s)
            .collect())
    }
}

/// Reduces transitions whose states are images to transitions over `components` ICA
/// components named `ic0`, `ic1`, …, fitted on every pre- and post-image; returns them
/// with the projection.
pub fn reduce(
    data: &Transitions,
    components: usize,
    seed: u64,
) -> Result<(Transitions, IcaProjection), LearnError> {
    let images: Vec<Vec<f64>> = data
        .rows
        .iter()
        .flat_map(|r| [r.pre.clone(), r.post.clone()])
        .collect();
    let p = IcaProjection::fit(&images, components, seed)?;
    let mut rows = Vec::with_capacity(data.rows.len());
    for r in &data.rows {
        rows.push(Row {
            pre: p.project(&r.pre)?,
            skill: r.skill,
            post: p.project(&r.post)?,
            executable: r.executable.clone(),
        });
    }
    Ok((
        Transitions {
            state_variables: (0..components).map(|c| format!("ic{c}")).collect(),
            skills: data.skills.clone(),
            rows,
        },
        p,
    ))
}
