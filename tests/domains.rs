//! The bundled datasets: regenerated from their seed they equal what is committed, byte
//! for byte; they read back through the typed reader with the structure data
//! collection promises; the reader's errors name file:line:col; the image path works.

use std::path::{Path, PathBuf};
use taskrepair::domains::collect::{collect, image_name, to_csv};
use taskrepair::domains::dataset::{
    parse, read_transitions, read_transitions_with, DatasetErrorKind, Observation,
};
use taskrepair::domains::{bundle, by_name, Domain, GrayImage, TaskFile, World};
use taskrepair::skills::{ChaCha, SkillModel};

fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("taskrepair-domains-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("readable") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).expect("inside").to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn datasets_regenerate_byte_for_byte() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    let tmp = scratch("regen");
    for name in ["blocks", "plates", "vials"] {
        let d = by_name(name).expect("domain");
        bundle::write_bundle(d.as_ref(), 1, &tmp.join(name)).expect("writes");
        let (a, b) = (committed.join(name), tmp.join(name));
        assert_eq!(files(&a), files(&b), "{name}: file lists differ");
        for f in files(&a) {
            let (x, y) = (
                std::fs::read(a.join(&f)).expect("read"),
                std::fs::read(b.join(&f)).expect("read"),
            );
            assert!(
                x == y,
                "{name}/{}: differs from a fresh `taskrepair datasets --seed 1`",
                f.display()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn datasets_read_back_with_the_collection_structure() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    for (name, rows) in [("blocks", 1050), ("vials", 860)] {
        let d = by_name(name).expect("domain");
        let t = read_transitions(&root.join(name).join("transitions.csv")).expect("reads");
        assert_eq!(t.rows.len(), rows, "{name}");
        assert_eq!(t.state_variables, d.state_variables());
        assert_eq!(t.skills, d.skills());
        let model = SkillModel::read_file(&root.join(name).join("ground_truth.skills.json"))
            .expect("model");
        let mut slips = 0;
        for (i, r) in t.rows.iter().enumerate() {
            assert!(r.executable.contains(&r.skill), "{name} row {i}");
            assert_eq!(r.step as usize, i % 20, "{name}: restarts every 20 steps");
            assert_eq!(r.episode as usize, i / 20);
            if i > 0 && r.step > 0 {
                // The same reading ends one step and starts the next.
                assert_eq!(t.rows[i - 1].post, r.pre, "{name} row {i}");
            }
            let (Observation::State(pre), Observation::State(post)) = (&r.pre, &r.post) else {
                panic!("{name}: numbers expected");
            };
            // Every reading lies in exactly one symbol of each factor (full model).
            for x in [pre, post] {
                let holding = model.holding(x).expect("state");
                assert_eq!(
                    holding.len(),
                    model.factors.len(),
                    "{name} row {i}: {holding:?}"
                );
            }
            if model.holding(pre).expect("s") == model.holding(post).expect("s") {
                slips += 1;
            }
        }
        // Only g_to_c can leave everything as it was (blocks); vials never fail.
        if name == "vials" {
            assert_eq!(slips, 0);
        } else {
            assert!(slips > 0);
        }
    }
}

#[test]
fn plates_dataset_reads_back_as_camera_images() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/plates");
    let t = read_transitions(&root.join("transitions.csv")).expect("reads");
    let d = by_name("plates").expect("domain");
    assert!(t.images);
    assert_eq!(t.rows.len(), taskrepair::domains::plates::TRANSITIONS);
    assert_eq!(t.skills, d.skills());
    let mut distinct = std::collections::HashSet::new();
    for (i, r) in t.rows.iter().enumerate() {
        assert!(r.executable.contains(&r.skill), "row {i}");
        assert_eq!(r.step as usize, i % 20, "restarts every 20 steps");
        if i > 0 && r.step > 0 {
            assert_eq!(t.rows[i - 1].post, r.pre, "row {i}: one reading per step");
        }
        for o in [&r.pre, &r.post] {
            let Observation::Image(p) = o else {
                panic!("row {i}: an image expected");
            };
            let img = taskrepair::domains::GrayImage::from_png(&std::fs::read(p).expect("image"))
                .expect("a greyscale PNG");
            assert_eq!((img.width, img.height), (120, 72), "{}", p.display());
            distinct.insert(img.pixels);
        }
    }
    // One reading per step: 500 rows in 25 episodes of 20 give 525 images, all
    // different (fresh pixel noise every time).
    assert_eq!(distinct.len(), 525);
}

fn at(e: taskrepair::domains::dataset::DatasetError) -> (usize, usize, DatasetErrorKind) {
    (e.line, e.col, e.kind)
}

#[test]
fn dataset_reader_errors_name_file_line_col() {
    let skills = vec!["go".to_string(), "stop".to_string()];
    let dir = Path::new(".");
    let head = "episode,step,pre_x,pre_y,skill,post_x,post_y,executable\n";
    let ok = format!("{head}0,0,1,2,go,1.5,2,go;stop\n0,1,1.5,2,stop,1,2,\n");
    let t = parse(&ok, "t.csv", dir, &skills).expect("parses");
    assert_eq!(t.rows.len(), 2);
    assert_eq!(t.rows[0].executable, vec![0, 1]);
    assert!(t.rows[1].executable.is_empty());
    assert_eq!(t.rows[0].post, Observation::State(vec![1.5, 2.0]));

    let e = parse(&format!("{head}0,0,1,2,go,1.5,2\n"), "t.csv", dir, &skills).expect_err("short");
    assert_eq!(
        at(e.clone()),
        (
            2,
            1,
            DatasetErrorKind::ColumnCount {
                expected: 8,
                found: 7
            }
        )
    );
    assert!(
        e.to_string()
            .starts_with("t.csv:2:1: wrong number of columns"),
        "{e}"
    );
    let e = parse(
        &format!("{head}0,0,1,abc,go,1.5,2,go\n"),
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("nan");
    assert_eq!(at(e), (2, 7, DatasetErrorKind::NotNumeric("abc".into())));
    let e = parse(
        &format!("{head}0,0,1,NaN,go,1.5,2,go\n"),
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("nan");
    assert_eq!(at(e), (2, 7, DatasetErrorKind::NotNumeric("NaN".into())));
    let e = parse(
        &format!("{head}0,0,1,2,jump,1.5,2,go\n"),
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("skill");
    assert_eq!(at(e), (2, 9, DatasetErrorKind::UnknownSkill("jump".into())));
    let e = parse(
        &format!("{head}0,0,1,2,go,1.5,2,go;fly\n"),
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("skill");
    assert_eq!(at(e), (2, 21, DatasetErrorKind::UnknownSkill("fly".into())));
    let e = parse(
        &format!("{head}x,0,1,2,go,1.5,2,go\n"),
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("int");
    assert_eq!(at(e), (2, 1, DatasetErrorKind::NotInteger("x".into())));
    let e = parse("0,0,1,2,go,1.5,2,go\n", "t.csv", dir, &skills).expect_err("header");
    assert_eq!(at(e), (1, 1, DatasetErrorKind::MissingHeader));
    let e = parse("", "t.csv", dir, &skills).expect_err("empty");
    assert_eq!(at(e), (1, 1, DatasetErrorKind::MissingHeader));
    let e = parse(
        "episode,step,pre_x,skill,post_y,executable\n",
        "t.csv",
        dir,
        &skills,
    )
    .expect_err("header");
    assert!(
        matches!(at(e.clone()), (1, 26, DatasetErrorKind::BadHeader(_))),
        "{e}"
    );
    // Without skills.txt beside it, read_transitions says which file is missing.
    let tmp = scratch("noskills");
    std::fs::write(tmp.join("t.csv"), &ok).expect("write");
    let e = read_transitions(&tmp.join("t.csv")).expect_err("no skills.txt");
    assert!(e.to_string().contains("skills.txt"), "{e}");
    let _ = std::fs::remove_dir_all(&tmp);
}

/// A camera domain for the image path: one object at two places, rendered as a bright
/// pixel on a dark 6×4 image.
struct Camera;

impl Domain for Camera {
    fn name(&self) -> &'static str {
        "camera"
    }
    fn state_variables(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn skills(&self) -> Vec<String> {
        vec!["left".into(), "right".into()]
    }
    fn random_world(&self, rng: &mut ChaCha) -> World {
        World {
            at: vec![rand::Rng::gen_range(rng, 0..2)],
        }
    }
    fn executable(&self, w: &World) -> Vec<bool> {
        vec![w.at[0] == 1, w.at[0] == 0]
    }
    fn execute(&self, w: &World, _skill: usize, _rng: &mut ChaCha) -> World {
        World {
            at: vec![1 - w.at[0]],
        }
    }
    fn observe(&self, w: &World, _rng: &mut ChaCha) -> Vec<f64> {
        vec![f64::from(w.at[0])]
    }
    fn render(&self, state: &[f64], _rng: &mut ChaCha) -> Option<GrayImage> {
        let mut pixels = vec![10u8; 24];
        pixels[if state[0] > 0.5 { 23 } else { 0 }] = 250;
        Some(GrayImage {
            width: 6,
            height: 4,
            pixels,
        })
    }
    fn ground_truth(&self) -> SkillModel {
        SkillModel {
            state_variables: self.state_variables(),
            factors: Vec::new(),
            symbols: Vec::new(),
            skills: Vec::new(),
            projection: None,
        }
    }
    fn tasks(&self) -> Vec<TaskFile> {
        Vec::new()
    }
}

#[test]
fn dataset_image_path_writes_pngs_and_reads_them_back() {
    let tmp = scratch("images");
    let data = collect(&Camera, 25, 3);
    // One image per reading: 2 episodes, so 25 + 2 images.
    assert_eq!(data.images.len(), 27);
    let s = bundle::write_bundle(&Camera, 3, &tmp).expect("writes");
    // The bundle collects `transitions()` rows (100 by default): 5 episodes.
    assert_eq!(s.images, 105);
    let csv = std::fs::read_to_string(tmp.join("transitions.csv")).expect("csv");
    assert_eq!(csv, to_csv(&Camera, &collect(&Camera, 100, 3)));
    assert!(
        csv.starts_with("episode,step,pre_image,skill,post_image,executable\n"),
        "{csv}"
    );
    let t = read_transitions(&tmp.join("transitions.csv")).expect("reads");
    assert!(t.images);
    for r in &t.rows {
        let Observation::Image(p) = &r.post else {
            panic!("image expected")
        };
        // A valid PNG with the rendered pixels.
        let dec = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(p).expect("png"),
        ));
        let mut reader = dec.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("png data");
        assert_eq!((info.width, info.height), (6, 4));
        let bright = buf[..24]
            .iter()
            .position(|&v| v == 250)
            .expect("bright pixel");
        let right = r.skill == 1;
        assert_eq!(bright == 23, right, "{}", p.display());
    }
    // A missing image and a file that is not a PNG are errors at their cell.
    let first = image_name(0);
    std::fs::write(tmp.join(&first), b"not a png").expect("write");
    let e = read_transitions_with(&tmp.join("transitions.csv"), &t.skills).expect_err("not png");
    assert!(matches!(e.kind, DatasetErrorKind::NotPng(..)), "{e}");
    assert_eq!((e.line, e.col), (2, 5));
    std::fs::remove_file(tmp.join(&first)).expect("rm");
    let e = read_transitions(&tmp.join("transitions.csv")).expect_err("missing");
    assert!(matches!(e.kind, DatasetErrorKind::MissingImage(_)), "{e}");
    let _ = std::fs::remove_dir_all(&tmp);
}
