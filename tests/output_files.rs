//! Output files from the command line: a device is written, not replaced; a symbolic
//! link is written through (the link stays); `-` is standard output; an output that is
//! one of the command's inputs, a folder or a path in no folder is refused before any
//! work, naming what would have been written; `datasets` replaces a folder whose
//! files would change only with `--force`.

use std::os::unix::fs::{symlink, FileTypeExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

fn patrol() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/examples/patrol.structuredslugs")
}

fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("taskrepair-outfiles-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn export(spec: &Path, out: &Path) -> Output {
    bin()
        .arg("export")
        .arg(spec)
        .args(["--to", "slugsin", "-o"])
        .arg(out)
        .output()
        .expect("runs")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn the_null_device_stays_a_device() {
    let o = export(&patrol(), Path::new("/dev/null"));
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let m = std::fs::metadata("/dev/null").expect("exists");
    assert!(m.file_type().is_char_device());
}

#[test]
fn a_link_is_written_through_and_stays_a_link() {
    let dir = scratch("link");
    let target = dir.join("real.slugsin");
    std::fs::write(&target, "old").unwrap();
    symlink("real.slugsin", dir.join("link.slugsin")).unwrap();
    let o = export(&patrol(), &dir.join("link.slugsin"));
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let m = std::fs::symlink_metadata(dir.join("link.slugsin")).unwrap();
    assert!(m.file_type().is_symlink(), "the link is still a link");
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.starts_with("[INPUT]"), "{text}");
}

#[test]
fn a_dash_is_standard_output() {
    let dir = scratch("dash");
    let o = bin()
        .current_dir(&dir)
        .arg("export")
        .arg(patrol())
        .args(["--to", "slugsin", "-o", "-"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("[INPUT]"));
    assert!(!dir.join("-").exists(), "no file named -");
}

#[test]
fn an_input_is_never_overwritten() {
    let dir = scratch("input");
    let spec = dir.join("spec.structuredslugs");
    std::fs::copy(patrol(), &spec).unwrap();
    let before = std::fs::read(&spec).unwrap();
    symlink(&spec, dir.join("alias.structuredslugs")).unwrap();
    for (args, what) in [
        (vec!["synth", "--dot"], "the DOT"),
        (vec!["synth", "--strategy"], "the strategy"),
    ] {
        for out in [spec.clone(), dir.join("alias.structuredslugs")] {
            let o = bin()
                .args(&args)
                .arg(&out)
                .arg(&spec)
                .output()
                .expect("runs");
            assert_eq!(o.status.code(), Some(1), "{args:?}");
            let e = err(&o);
            assert!(
                e.contains(&format!("cannot write {what} to")) && e.contains("is an input"),
                "{e}"
            );
        }
    }
    let o = export(&spec, &spec);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("cannot write the spec to"), "{}", err(&o));
    assert_eq!(
        std::fs::read(&spec).unwrap(),
        before,
        "the input is untouched"
    );
}

#[test]
fn a_folder_or_a_missing_folder_is_refused_before_the_work() {
    let dir = scratch("folder");
    let o = export(&patrol(), &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("it is a folder"), "{}", err(&o));
    let o = export(&patrol(), &dir.join("no/such/out.slugsin"));
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("there is no folder"), "{}", err(&o));
}

#[test]
fn datasets_replaces_a_changed_folder_only_with_force() {
    let dir = scratch("datasets");
    let gen = |force: bool| {
        let mut c = bin();
        c.args(["datasets", "--domain", "blocks", "--out"])
            .arg(&dir);
        if force {
            c.arg("--force");
        }
        c.output().expect("runs")
    };
    assert_eq!(gen(false).status.code(), Some(0));
    let again = gen(false);
    assert_eq!(again.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&again.stdout).contains("(unchanged)"));
    let skills = dir.join("blocks/skills.txt");
    let truth = std::fs::read(&skills).unwrap();
    std::fs::write(&skills, "edited by hand\n").unwrap();
    std::fs::write(dir.join("blocks/mine.txt"), "mine").unwrap();
    let o = gen(false);
    assert_eq!(o.status.code(), Some(1));
    let e = err(&o);
    assert!(
        e.contains("2 file(s) would change or go (mine.txt, skills.txt)") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_to_string(&skills).unwrap(),
        "edited by hand\n",
        "untouched"
    );
    assert_eq!(gen(true).status.code(), Some(0));
    assert_eq!(std::fs::read(&skills).unwrap(), truth, "regenerated");
    assert!(!dir.join("blocks/mine.txt").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "no temporary folder left: {leftovers:?}"
    );
}

#[test]
fn a_failed_write_still_prints_the_answer_and_says_what_failed() {
    // Writing to /dev/full fails with "no space left": after the checks, at the write.
    let o = bin()
        .arg("synth")
        .arg(patrol())
        .args(["--strategy", "/dev/full"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("realizable"));
    let e = err(&o);
    assert!(e.contains("cannot write the strategy: /dev/full:"), "{e}");
}
