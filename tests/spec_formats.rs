//! File-format tests of the spec readers and writers against the conformance data.

use std::path::{Path, PathBuf};
use taskrepair::spec::{slugsin, spec_equal, structured, write, Spec};

fn conformance() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/conformance"
    ))
}

fn spec_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            spec_files(&p, out);
        } else if matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("slugsin" | "structuredslugs")
        ) {
            out.push(p);
        }
    }
}

fn all_specs() -> Vec<PathBuf> {
    let mut v = Vec::new();
    spec_files(&conformance(), &mut v);
    assert!(v.len() >= 60, "found only {} spec files", v.len());
    v
}

#[test]
fn spec_conformance_files_parse_and_round_trip() {
    for p in all_specs() {
        let spec = Spec::read_file(&p).unwrap_or_else(|e| panic!("{e}"));
        let name = p.display().to_string();
        let s = write::to_structuredslugs(&spec);
        let back = structured::parse(&s, &name).unwrap_or_else(|e| panic!("{e}\n{s}"));
        assert!(
            spec_equal(&spec, &back),
            "structured round trip differs: {name}"
        );
        let t = write::to_slugsin(&spec);
        let back = slugsin::parse(&t, &name).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            spec_equal(&spec.to_plain(), &back),
            "slugsin round trip differs: {name}"
        );
    }
}

/// Writes both formats of every conformance spec to `$SPEC_DUMP_DIR` (for checking them
/// with Slugs by hand); does nothing when the variable is unset.
#[test]
fn spec_dump_for_slugs() {
    let Ok(dir) = std::env::var("SPEC_DUMP_DIR") else {
        return;
    };
    for p in all_specs() {
        let spec = Spec::read_file(&p).unwrap();
        let stem = p.file_stem().unwrap().to_string_lossy().to_string();
        std::fs::write(format!("{dir}/{stem}.slugsin"), write::to_slugsin(&spec)).unwrap();
        std::fs::write(
            format!("{dir}/{stem}.structuredslugs"),
            write::to_structuredslugs(&spec),
        )
        .unwrap();
    }
}

/// Parses every `.slugsin` in `$SPEC_CHECK_DIR` (e.g. output of Slugs' compiler); does
/// nothing when the variable is unset.
#[test]
fn spec_check_external_slugsin() {
    let Ok(dir) = std::env::var("SPEC_CHECK_DIR") else {
        return;
    };
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) == Some("slugsin") {
            Spec::read_file(&p).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

/// For every `X.structuredslugs` in `$SPEC_COMPARE_DIR` with a `X.slugsin` beside it
/// (Slugs' compiler's output), checks that our reading of the structured file and our
/// reading of the compiled file agree line by line on random valuations. Does nothing when
/// the variable is unset.
#[test]
fn spec_compare_with_slugs_compiler() {
    use taskrepair::logic::Program;
    let Ok(dir) = std::env::var("SPEC_COMPARE_DIR") else {
        return;
    };
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) != Some("structuredslugs") {
            continue;
        }
        let c = p.with_extension("slugsin");
        let ours = Spec::read_file(&p).unwrap();
        let theirs = Spec::read_file(&c).unwrap();
        let ours = ours.to_plain();
        assert_eq!(ours.vocab.len(), theirs.vocab.len());
        for s in taskrepair::spec::Section::FORMULAS {
            let (a, b) = (ours.formulas(s), theirs.formulas(s));
            assert_eq!(a.len(), b.len(), "{} {:?}", p.display(), s);
            for (x, y) in a.iter().zip(&b) {
                let px = Program::compile(&ours.arena, *x);
                let py = Program::compile(&theirs.arena, *y);
                let mut sc = Vec::new();
                for _ in 0..300 {
                    let w = ours.vocab.words();
                    let cur: Vec<u64> = (0..w).map(|_| rnd()).collect();
                    let next: Vec<u64> = (0..w).map(|_| rnd()).collect();
                    assert_eq!(
                        px.eval(&cur, &next, &mut sc),
                        py.eval(&cur, &next, &mut sc),
                        "{} {:?}",
                        p.display(),
                        s
                    );
                }
            }
        }
    }
}
