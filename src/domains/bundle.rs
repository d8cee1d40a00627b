//! One domain's folder of `datasets/` (what `taskrepair datasets` writes):
//! `transitions.csv` (+ `images/` for camera domains), `skills.txt` (the given skills),
//! `ground_truth.skills.json`, `predicates.json` (the base task's, if it uses any and
//! names no example images, whose paths are relative to `tasks/`),
//! `tasks/<name>.structuredslugs` (+ `<name>.predicates.json` with the example images it
//! names, and `<name>.skills.json`
//! when the task is posed over another model than the ground truth),
//! `expected_repairs.json` and a generated `README.md`. Everything follows from the
//! seed, byte for byte.

use super::collect::{collect, to_csv};
use super::Domain;
use crate::skills::encode::encode_skills;
use crate::skills::SkillModel;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A file of the bundle could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct BundleError {
    /// The file or folder.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// The Table-1 figures of a skill model.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Figures {
    /// Given (unpartitioned) skills.
    pub given_skills: usize,
    /// Partitioned skills (system variables).
    pub partitions: usize,
    /// Symbols.
    pub symbols: usize,
    /// Factors.
    pub factors: usize,
    /// Lines of φ_skills: preconditions, effects, the frame axiom and both mutual
    /// exclusions (now and next).
    pub formulas: usize,
}

/// The figures of `model` (0 formulas if it does not encode, which a validated model
/// always does).
pub fn figures(model: &SkillModel) -> Figures {
    let formulas = encode_skills(model).map_or(0, |s| {
        s.env_trans.len() + s.sys_trans.len() + s.env_trans_hard.len() + s.sys_trans_hard.len()
    });
    Figures {
        given_skills: model.skills.len(),
        partitions: model.skill_vars().len(),
        symbols: model.symbols.len(),
        factors: model.factors.len(),
        formulas,
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Summary {
    /// Transitions.
    pub rows: usize,
    /// Images.
    pub images: usize,
    /// Episodes.
    pub episodes: usize,
    /// Files written.
    pub files: usize,
}

fn write(path: &Path, bytes: &[u8], files: &mut usize) -> Result<(), BundleError> {
    *files += 1;
    std::fs::write(path, bytes).map_err(|e| BundleError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn mkdir(path: &Path) -> Result<(), BundleError> {
    std::fs::create_dir_all(path).map_err(|e| BundleError {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Writes `domain`'s bundle, collected with `seed`, into `dir` (created; its `images/`
/// and `tasks/` are replaced so that no stale file stays).
pub fn write_bundle(domain: &dyn Domain, seed: u64, dir: &Path) -> Result<Summary, BundleError> {
    mkdir(dir)?;
    for sub in ["images", "tasks"] {
        let p = dir.join(sub);
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| BundleError {
                path: p.clone(),
                message: e.to_string(),
            })?;
        }
    }
    let mut files = 0;
    let data = collect(domain, domain.transitions(), seed);
    write(
        &dir.join("transitions.csv"),
        to_csv(domain, &data).as_bytes(),
        &mut files,
    )?;
    if !data.images.is_empty() {
        mkdir(&dir.join("images"))?;
        for (i, img) in data.images.iter().enumerate() {
            let p = dir.join(super::collect::image_name(i));
            write(&p, &img.to_png(), &mut files)?;
        }
    }
    let mut skills = domain.skills().join("\n");
    skills.push('\n');
    write(&dir.join("skills.txt"), skills.as_bytes(), &mut files)?;
    let truth = domain.ground_truth();
    write(
        &dir.join("ground_truth.skills.json"),
        (truth.to_json() + "\n").as_bytes(),
        &mut files,
    )?;
    let tasks = domain.tasks();
    if let Some(p) = tasks
        .iter()
        .find(|t| t.name == "base" && t.images.is_empty())
        .and_then(|t| t.predicates.as_ref())
    {
        write(&dir.join("predicates.json"), p.as_bytes(), &mut files)?;
    }
    mkdir(&dir.join("tasks"))?;
    let mut task_rows = String::new();
    // Example images shared by several tasks' predicates are written once.
    let mut written_images: Vec<PathBuf> = Vec::new();
    for t in &tasks {
        let base = dir.join("tasks");
        write(
            &base.join(format!("{}.structuredslugs", t.name)),
            t.text.as_bytes(),
            &mut files,
        )?;
        let mut extra = String::new();
        if let Some(p) = &t.predicates {
            write(
                &base.join(format!("{}.predicates.json", t.name)),
                p.as_bytes(),
                &mut files,
            )?;
            let _ = write!(extra, " `--predicates tasks/{}.predicates.json`", t.name);
            for (name, im) in &t.images {
                let p = base.join(name);
                if written_images.contains(&p) {
                    continue;
                }
                if let Some(parent) = p.parent() {
                    mkdir(parent)?;
                }
                write(&p, &im.to_png(), &mut files)?;
                written_images.push(p);
            }
        }
        let model = domain.task_model(&t.name);
        let model_file = if model != truth {
            let f = format!("tasks/{}.skills.json", t.name);
            write(
                &dir.join(&f),
                (model.to_json() + "\n").as_bytes(),
                &mut files,
            )?;
            f
        } else {
            "ground_truth.skills.json".to_string()
        };
        let _ = writeln!(
            task_rows,
            "| `tasks/{}.structuredslugs` | `{model_file}`{extra} | {} |",
            t.name,
            if t.realizable {
                "realizable"
            } else {
                "unrealizable"
            }
        );
    }
    let repairs = domain.expected_repairs();
    // Plain structs of strings and finite numbers always serialize.
    let json = serde_json::to_string_pretty(&repairs).unwrap_or_default() + "\n";
    write(
        &dir.join("expected_repairs.json"),
        json.as_bytes(),
        &mut files,
    )?;
    let episodes = data.rows.last().map_or(0, |r| r.episode + 1);
    let f = figures(&truth);
    let mut readme = format!(
        "# {name}\n\nGenerated by `taskrepair datasets --seed {seed}` (do not edit; rerun it).\n\n\
         | file | what |\n| --- | --- |\n\
         | `transitions.csv` | {rows} transitions in {episodes} episodes of up to 20 steps: `episode,step,pre_*,skill,post_*,executable` (read with `domains::dataset::read_transitions`) |\n",
        name = domain.name(),
        rows = data.rows.len(),
    );
    if !data.images.is_empty() {
        let _ = writeln!(
            readme,
            "| `images/` | {} camera images (PNG), referenced from the CSV |",
            data.images.len()
        );
    }
    let _ = write!(
        readme,
        "| `skills.txt` | the {} given skills |\n\
         | `ground_truth.skills.json` | the true model: {} partitions, {} symbols over {} factors, {} formulas in φ_skills |\n\
         | `expected_repairs.json` | per unrealizable task, the skills `domains.md` expects a repair to add |\n\n\
         ## Tasks\n\nEncode with `taskrepair encode MODEL TASK [--predicates FILE]`.\n\n\
         | task | model | answer (both semantics) |\n| --- | --- | --- |\n{task_rows}",
        f.given_skills, f.partitions, f.symbols, f.factors, f.formulas
    );
    write(&dir.join("README.md"), readme.as_bytes(), &mut files)?;
    Ok(Summary {
        rows: data.rows.len(),
        images: data.images.len(),
        episodes,
        files,
    })
}
