//! The malformed-input corpus (`tests/malformed/`): every file must give exactly the
//! error listed for it in `tests/malformed/errors.tsv` (`file:line:col: message`
//! where there is a position), exit code 1, no panic and no hang, for every command that
//! reads a spec (`synth`, `export`, `bench`). Pathological inputs too big to commit (a
//! 100,000-deep formula, a 50 MB line) are generated here at test time.
//!
//! `MALFORMED_BLESS=1 cargo test --test malformed` rewrites `errors.tsv` from the
//! current messages (review the diff before committing it).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed")
}

/// Runs the binary with `args` in folder `dir`, killing it after `limit`.
fn run_in(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_taskrepair"))
        .args(args)
        .current_dir(dir)
        .env_remove("SLUGS")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run taskrepair");
    // Drain the pipes on threads so a chatty child cannot block on a full pipe.
    let mut out = child.stdout.take().expect("piped");
    let mut err = child.stderr.take().expect("piped");
    let t_out = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = out.read_to_end(&mut b);
        b
    });
    let t_err = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = err.read_to_end(&mut b);
        b
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("taskrepair {args:?} did not finish within {limit:?} (hang)");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Output {
        status,
        stdout: t_out.join().expect("stdout reader"),
        stderr: t_err.join().expect("stderr reader"),
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The corpus files (everything but `errors.tsv`), sorted.
fn files() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(corpus())
        .expect("tests/malformed exists")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n != "errors.tsv" && !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

/// `errors.tsv`: file name, then the exact error (without the `error: ` prefix).
fn expected() -> Vec<(String, String)> {
    tsv_rows(&corpus().join("errors.tsv"))
}

/// The rows of an `errors.tsv` (after its header): name, then the exact error.
fn tsv_rows(tsv: &Path) -> Vec<(String, String)> {
    std::fs::read_to_string(tsv)
        .expect("errors.tsv")
        .lines()
        .skip(1)
        .filter(|l| !l.is_empty())
        .map(|l| {
            let (f, m) = l.split_once('\t').expect("two columns");
            (f.to_string(), m.to_string())
        })
        .collect()
}

/// Reads the expected errors of a corpus whose entries are `names` (sorted): with
/// `MALFORMED_BLESS` set, first rewrites `tsv` from what `run` gives now (review the diff
/// before committing it). Asserts the file lists exactly the entries, in order.
fn expected_errors(
    tsv: &Path,
    header: &str,
    names: &[String],
    run: impl Fn(&str) -> String,
) -> Vec<(String, String)> {
    if std::env::var_os("MALFORMED_BLESS").is_some() {
        let mut out = format!("{header}\terror\n");
        for n in names {
            out.push_str(&format!("{n}\t{}\n", run(n)));
        }
        std::fs::write(tsv, out).expect("write errors.tsv");
    }
    let expected = tsv_rows(tsv);
    assert_eq!(
        expected.iter().map(|(f, _)| f).collect::<Vec<_>>(),
        names.iter().collect::<Vec<_>>(),
        "{} must list exactly the corpus entries, sorted",
        tsv.display()
    );
    expected
}

const LIMIT: Duration = Duration::from_secs(30);

/// Checks one failed run: exit code 1, stdout empty, exactly one stderr line
/// `error: <message>`, no panic. Returns the message.
fn single_error(o: &Output, what: &str) -> String {
    let err = text(&o.stderr);
    assert!(!err.contains("panicked"), "{what} panicked: {err}");
    assert_eq!(o.status.code(), Some(1), "{what}: exit code; stderr: {err}");
    assert!(o.stdout.is_empty(), "{what}: stdout {}", text(&o.stdout));
    let line = err.strip_suffix('\n').unwrap_or(&err);
    assert!(
        !line.contains('\n'),
        "{what}: more than one stderr line: {err}"
    );
    line.strip_prefix("error: ")
        .unwrap_or_else(|| panic!("{what}: no 'error: ' prefix: {err}"))
        .to_string()
}

#[test]
fn malformed_corpus_gives_the_expected_errors() {
    let dir = corpus();
    let files = files();
    assert!(files.len() >= 60, "only {} corpus files", files.len());
    let expected = expected_errors(&dir.join("errors.tsv"), "file", &files, |f| {
        single_error(&run_in(&dir, &["synth", f], LIMIT), f)
    });
    let mut failures = Vec::new();
    for (f, want) in &expected {
        for cmd in [
            vec!["synth", f.as_str()],
            vec!["synth", f.as_str(), "--json", "--robotics-init"],
            vec!["export", f.as_str(), "--to", "slugsin"],
            vec![
                "export",
                f.as_str(),
                "--to",
                "structuredslugs",
                "-o",
                "out.tmp",
            ],
        ] {
            let o = run_in(&dir, &cmd, LIMIT);
            let got = single_error(&o, &format!("{cmd:?}"));
            if &got != want {
                failures.push(format!("{cmd:?}\n  want: {want}\n  got:  {got}"));
            }
        }
    }
    assert!(
        !dir.join("out.tmp").exists(),
        "export wrote a file for bad input"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn malformed_corpus_messages_name_a_position() {
    // Every message starts with the file name; those with a position have line and
    // column numbers in range, and only the whole-file errors have none.
    let whole_file = [
        "no section found",
        "file is not valid UTF-8",
        "cannot read file",
    ];
    for (f, msg) in expected() {
        let rest = msg
            .strip_prefix(&format!("{f}:"))
            .unwrap_or_else(|| panic!("{f}: message does not start with the file: {msg}"));
        let mut parts = rest.splitn(3, ':');
        let line = parts.next().and_then(|p| p.parse::<u32>().ok());
        let col = parts.next().and_then(|p| p.parse::<u32>().ok());
        match (line, col) {
            (Some(l), Some(c)) => {
                let lines = std::fs::read(corpus().join(&f))
                    .expect("corpus file")
                    .split(|&b| b == b'\n' || b == b'\r')
                    .count() as u32;
                assert!(
                    l >= 1 && l <= lines.max(1) && c >= 1,
                    "{f}: position out of range: {msg}"
                );
            }
            _ => assert!(
                whole_file.iter().any(|w| rest.trim_start().starts_with(w)),
                "{f}: no position: {msg}"
            ),
        }
    }
}

#[test]
fn bench_on_the_corpus_reports_every_file_as_an_error() {
    let dir = corpus();
    let o = run_in(&dir, &["bench", "--json", "."], Duration::from_secs(120));
    let err = text(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(o.status.code(), Some(1), "{err}");
    let rows: Vec<serde_json::Value> = text(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let specs = files()
        .into_iter()
        .filter(|f| f.ends_with(".slugsin") || f.ends_with(".structuredslugs"))
        .count();
    assert_eq!(rows.len(), specs);
    let expected: std::collections::HashMap<String, String> = expected().into_iter().collect();
    for r in &rows {
        assert_eq!(r["answer"], "error", "{r}");
        let spec = r["spec"].as_str().expect("spec name");
        let msg = r["error"].as_str().expect("error message");
        // bench names files by their path under the folder ("./NAME").
        assert!(
            msg.ends_with(expected[spec].split_once(':').map_or("", |p| p.1)),
            "{spec}: {msg}"
        );
    }
}

/// A scratch folder for generated inputs.
fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("taskrepair-hostile-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

const HEAD: &str = "[INPUT]\na\n\n[OUTPUT]\nb\n\n";

/// Runs `synth` on `text` written to `name`; returns the output and the seconds taken.
fn synth_text(dir: &Path, name: &str, body: &[u8], limit: Duration) -> (Output, f64) {
    std::fs::write(dir.join(name), body).expect("write input");
    let t = Instant::now();
    let o = run_in(dir, &["synth", name], limit);
    let secs = t.elapsed().as_secs_f64();
    assert!(!text_has_panic(&o), "{name}: {}", text(&o.stderr));
    (o, secs)
}

fn text_has_panic(o: &Output) -> bool {
    text(&o.stderr).contains("panicked")
}

#[test]
fn deep_formulas_are_bounded_or_fine() {
    const N: usize = 100_000;
    let dir = scratch("deep");
    let deep = |f: String| format!("{HEAD}[SYS_TRANS]\n{f}\n").into_bytes();
    // Infix nesting beyond the parser's depth limit: a clear error, never a stack overflow.
    let too_deep = format!(
        "formula nested deeper than {} levels",
        taskrepair::spec::structured::MAX_DEPTH
    );
    for (name, f) in [
        (
            "parens.structuredslugs",
            format!("{}b'{}", "(".repeat(N), ")".repeat(N)),
        ),
        (
            "brackets.structuredslugs",
            // (not at the start of the line, where a bracket opens a section header)
            format!("a & {}b'{}", "[".repeat(N), "]".repeat(N)),
        ),
        ("nots.structuredslugs", format!("{}b'", "!".repeat(N))),
        ("tildes.structuredslugs", format!("{}b'", "~ ".repeat(N))),
        (
            "next_parens.structuredslugs",
            format!("next{}b{}", "(".repeat(N), ")".repeat(N)),
        ),
        (
            "mixed.structuredslugs",
            "(!".repeat(N) + "b'" + &")".repeat(N),
        ),
    ] {
        let (o, secs) = synth_text(&dir, name, &deep(f), LIMIT);
        let msg = single_error(&o, name);
        assert!(msg.starts_with(&format!("{name}:8:")), "{msg}");
        assert!(msg.ends_with(&too_deep), "{name}: {msg}");
        assert!(secs < 10.0, "{name}: {secs} s");
    }
    // Prefix formulas (both formats) are parsed with an explicit stack: they work.
    let chain = |op: &str| format!("{}b'", format!("{op} a ").repeat(N));
    for (name, body) in [
        (
            "prefix_nots.structuredslugs",
            deep(format!("{}b'", "! ".repeat(N))),
        ),
        ("prefix_ands.structuredslugs", deep(chain("&"))),
        (
            "prefix_nots.slugsin",
            format!(
                "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}b'\n",
                "! ".repeat(N)
            )
            .into_bytes(),
        ),
        (
            "prefix_ands.slugsin",
            format!("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}\n", chain("&")).into_bytes(),
        ),
        (
            "prefix_ors.slugsin",
            format!("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}\n", chain("|")).into_bytes(),
        ),
        (
            "prefix_xors.slugsin",
            format!("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}\n", chain("^")).into_bytes(),
        ),
        (
            "left_ands.slugsin",
            format!(
                "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}b'{}\n",
                "& ".repeat(N),
                " a".repeat(N)
            )
            .into_bytes(),
        ),
        ("memo_chain.slugsin", {
            let mut s = format!("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n$ {} b'", N + 1);
            for k in 0..N {
                s.push_str(&format!(" ^ ? {k} a"));
            }
            s.push('\n');
            s.into_bytes()
        }),
    ] {
        let (o, secs) = synth_text(&dir, name, &body, Duration::from_secs(60));
        let code = o.status.code();
        assert!(
            matches!(code, Some(10 | 20)),
            "{name}: exit {code:?}: {}",
            text(&o.stderr)
        );
        assert!(secs < 30.0, "{name}: {secs} s");
        // Writing the deep formula back must not recurse either.
        for to in ["slugsin", "structuredslugs"] {
            let o = run_in(&dir, &["export", name, "--to", to, "-o", "back.tmp"], LIMIT);
            assert_eq!(
                o.status.code(),
                Some(0),
                "{name} to {to}: {}",
                text(&o.stderr)
            );
        }
    }
}

#[test]
fn fifty_megabyte_lines_are_handled() {
    const MB50: usize = 50 << 20;
    let dir = scratch("long");
    let cases: Vec<(&str, Vec<u8>, Option<&str>)> = vec![
        // A long comment is skipped.
        (
            "comment.structuredslugs",
            format!("{HEAD}# {}\n[SYS_LIVENESS]\nb\n", "x".repeat(MB50)).into_bytes(),
            None,
        ),
        // A long formula: over `MAX_LINE_TOKENS`, refused before its tokens are stored.
        (
            "formula.structuredslugs",
            format!("{HEAD}[SYS_TRANS]\nb' | {}a\n", "a | ".repeat(MB50 / 4)).into_bytes(),
            Some("8:1: the line has more than 10000000 tokens"),
        ),
        // The same without spaces: the infix lexer stops at the limit.
        (
            "formula_no_spaces.structuredslugs",
            format!("{HEAD}[SYS_TRANS]\nb'|{}a\n", "a|".repeat(MB50 / 2)).into_bytes(),
            Some("the line has more than 10000000 tokens"),
        ),
        // A formula line just under the token limit is read and solved.
        (
            "formula_9m_tokens.structuredslugs",
            format!("{HEAD}[SYS_TRANS]\nb' | {}a\n", "a | ".repeat(4_400_000)).into_bytes(),
            None,
        ),
        // A prefix chain of 13 million operators: over `MAX_LINE_TOKENS`.
        (
            "formula.slugsin",
            format!(
                "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\n{}b'{}\n",
                "| ".repeat(MB50 / 4),
                " a".repeat(MB50 / 4)
            )
            .into_bytes(),
            Some("6:1: the line has more than 10000000 tokens"),
        ),
        // 3 MB of integer comparisons with different constants (each a few hundred
        // nodes): stopped at the node limit instead of taking gigabytes.
        (
            "comparisons.structuredslugs",
            {
                let mut s = String::from("[INPUT]\nx: 0...1000000000000000000\ny: 0...1000000000000000000\n[OUTPUT]\nb\n[SYS_TRANS]\n");
                for i in 1..200_000 {
                    s.push_str(&format!("x + {i} < y | "));
                }
                s.push_str("b'\n");
                s.into_bytes()
            },
            Some("the formulas need more than 10000000 nodes"),
        ),
        // A long undeclared name: an error whose message stays short.
        (
            "name.structuredslugs",
            format!("{HEAD}[SYS_TRANS]\nb' | {}\n", "n".repeat(MB50)).into_bytes(),
            Some("undeclared variable"),
        ),
        // A long line of garbage stops at its first character.
        (
            "garbage.structuredslugs",
            format!("{HEAD}[SYS_TRANS]\n{}\n", "%".repeat(MB50)).into_bytes(),
            Some("unexpected character '%'"),
        ),
        // A long declaration.
        (
            "declaration.structuredslugs",
            format!("[INPUT]\nx: 0...{}\n", "9".repeat(MB50)).into_bytes(),
            Some("bad integer range"),
        ),
    ];
    for (name, body, err) in cases {
        let (o, secs) = synth_text(&dir, name, &body, Duration::from_secs(120));
        assert!(secs < 60.0, "{name}: {secs} s");
        match err {
            None => assert!(
                matches!(o.status.code(), Some(10 | 20)),
                "{name}: {:?} {}",
                o.status.code(),
                text(&o.stderr)
            ),
            Some(e) => {
                let msg = single_error(&o, name);
                assert!(msg.contains(e), "{name}: {msg}");
                assert!(msg.len() < 1000, "{name}: message of {} bytes", msg.len());
            }
        }
        let _ = std::fs::remove_file(dir.join(name));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn line_endings_and_byte_order_marks_are_accepted() {
    let dir = scratch("endings");
    let spec = "[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\nb' <-> a'\n\n[ENV_LIVENESS]\na\n\n[SYS_LIVENESS]\nb\n";
    for (name, body) in [
        ("lf.structuredslugs", spec.to_string()),
        ("crlf.structuredslugs", spec.replace('\n', "\r\n")),
        ("cr.structuredslugs", spec.replace('\n', "\r")),
        ("bom.structuredslugs", format!("\u{feff}{spec}")),
        (
            "bom_crlf.structuredslugs",
            format!("\u{feff}{}", spec.replace('\n', "\r\n")),
        ),
        (
            "no_final_newline.structuredslugs",
            spec.trim_end().to_string(),
        ),
        (
            "tabs.structuredslugs",
            spec.replace("b' <-> a'", "\tb'\t<->\ta'\t"),
        ),
    ] {
        let (o, _) = synth_text(&dir, name, body.as_bytes(), LIMIT);
        assert_eq!(o.status.code(), Some(10), "{name}: {}", text(&o.stderr));
    }
    // Comparisons outside a variable's range are false, not errors (as in Slugs).
    let ints = "[INPUT]\nx: 0...3\n[OUTPUT]\ny: 0...3\n[SYS_TRANS]\ny' = x' + 1 | x' = 3\ny' != 99999\n[SYS_LIVENESS]\ny = 4 | y = 0\n";
    let (o, _) = synth_text(&dir, "ints.structuredslugs", ints.as_bytes(), LIMIT);
    assert!(
        matches!(o.status.code(), Some(10 | 20)),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn bad_command_lines_and_files_exit_1() {
    let dir = scratch("cli");
    std::fs::write(
        dir.join("ok.structuredslugs"),
        format!("{HEAD}[SYS_LIVENESS]\nb\n"),
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("folder.structuredslugs")).unwrap();
    std::fs::write(dir.join("empty_folder_marker"), "").unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["synth", "missing.structuredslugs"],
        vec!["synth", "folder.structuredslugs"],
        vec!["synth", "ok.structuredslugs", "--time-limit", "-1"],
        vec!["synth", "ok.structuredslugs", "--time-limit", "nan"],
        vec!["synth", "ok.structuredslugs", "--time-limit", "inf"],
        vec!["synth", "ok.structuredslugs", "--time-limit", "soon"],
        vec!["synth", "ok.structuredslugs", "--max-states", "-5"],
        vec!["synth", "ok.structuredslugs", "--max-memory", "lots"],
        vec![
            "synth",
            "ok.structuredslugs",
            "--strategy",
            "no/such/dir/s.json",
        ],
        vec!["export", "ok.structuredslugs", "--to", "pdf"],
        vec![
            "export",
            "ok.structuredslugs",
            "--to",
            "slugsin",
            "-o",
            "no/such/dir/x",
        ],
        vec!["export", "missing.slugsin", "--to", "slugsin"],
        vec!["bench", "no_such_folder"],
        vec!["bench", "ok.structuredslugs", "--timeout", "0"],
        vec![
            "bench",
            "ok.structuredslugs",
            "--jsonl",
            "no/such/dir/rows.jsonl",
        ],
        vec!["synth", "ok.structuredslugs", "--no-such-flag"],
    ];
    for args in cases {
        let o = run_in(&dir, &args, LIMIT);
        let err = text(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.trim().is_empty(), "{args:?}: no message");
    }
    // Devices: an empty one, and an endless one that must not be read to the end.
    let o = run_in(&dir, &["synth", "/dev/null"], LIMIT);
    assert!(single_error(&o, "/dev/null").starts_with("/dev/null: no section found"));
    let o = run_in(&dir, &["synth", "/dev/zero"], LIMIT);
    assert_eq!(
        single_error(&o, "/dev/zero"),
        "/dev/zero: file is larger than 1073741824 bytes; specs this large are not supported"
    );

    // A .slugsin name that .structuredslugs cannot declare: export refuses, clearly.
    std::fs::write(
        dir.join("odd.slugsin"),
        "[INPUT]\nleft-arm\n[OUTPUT]\nb\n[SYS_TRANS]\n| b left-arm\n",
    )
    .unwrap();
    let o = run_in(
        &dir,
        &["export", "odd.slugsin", "--to", "structuredslugs"],
        LIMIT,
    );
    assert_eq!(
        single_error(&o, "export odd.slugsin"),
        "odd.slugsin: variable 'left-arm' cannot be written in .structuredslugs (names there start with a letter, '_', '.' or '@' and continue with letters, digits, '_', '.' or '@', and are not keywords)"
    );
    let o = run_in(&dir, &["export", "odd.slugsin", "--to", "slugsin"], LIMIT);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));

    // A malformed expected.tsv is an error, not a panic.
    let b = dir.join("b");
    std::fs::create_dir_all(&b).unwrap();
    std::fs::write(
        b.join("ok.structuredslugs"),
        format!("{HEAD}[SYS_LIVENESS]\nb\n"),
    )
    .unwrap();
    for tsv in [
        "",
        "file\n",
        "nonsense\tcolumns\n",
        "file\tslugs\n\u{0}\t\t\t\n",
    ] {
        std::fs::write(b.join("expected.tsv"), tsv).unwrap();
        let o = run_in(&b, &["bench", "."], LIMIT);
        let err = text(&o.stderr);
        assert!(!err.contains("panicked"), "{tsv:?}: {err}");
        assert!(matches!(o.status.code(), Some(0 | 1)), "{tsv:?}: {err}");
    }
    std::fs::write(b.join("expected.tsv"), b"file\tslugs\n\xff\xfe\n").unwrap();
    let o = run_in(&b, &["bench", "."], LIMIT);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
}

/// The malformed skill models and task predicates (`tests/malformed-skills/`): each gives
/// exactly the error in its `errors.tsv`, with the file, line and column, exit code 1 and
/// no output file. Models are read by `encode MODEL task.structuredslugs`; files named
/// `predicates_*` are given as `--predicates` to a valid model and task.
#[test]
fn malformed_skill_models_give_the_expected_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed-skills");
    let toy = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/examples/skills_toy");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/malformed-skills exists")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".json"))
        .collect();
    files.sort();
    assert!(files.len() >= 40, "only {} files", files.len());
    let run = |f: &str| {
        let model = toy.join("skills.json");
        let task = toy.join("task_predicates.structuredslugs");
        let args: Vec<&str> = if f.starts_with("predicates_") {
            vec![
                "encode",
                model.to_str().expect("utf-8 path"),
                task.to_str().expect("utf-8 path"),
                "--predicates",
                f,
                "-o",
                "out.tmp",
            ]
        } else {
            vec!["encode", f, "task.structuredslugs", "-o", "out.tmp"]
        };
        let o = run_in(&dir, &args, LIMIT);
        single_error(&o, f)
    };
    let expected = expected_errors(&dir.join("errors.tsv"), "file", &files, run);
    let mut failures = Vec::new();
    for (f, want) in &expected {
        // Every message names the file, a line and a column.
        let rest = want.strip_prefix(&format!("{f}:")).unwrap_or("");
        let mut parts = rest.splitn(3, ':');
        let line = parts.next().and_then(|p| p.parse::<usize>().ok());
        let col = parts.next().and_then(|p| p.parse::<usize>().ok());
        if !matches!((line, col), (Some(l), Some(c)) if l >= 1 && c >= 1) {
            failures.push(format!("{f}: no file:line:col in {want}"));
        }
        let got = run(f);
        if &got != want {
            failures.push(format!("{f}\n  want: {want}\n  got:  {got}"));
        }
    }
    assert!(
        !dir.join("out.tmp").exists(),
        "encode wrote a file for bad input"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The malformed datasets (`tests/malformed-datasets/<case>/transitions.csv` with its
/// `skills.txt` and images): each gives exactly the error in `errors.tsv`, with the file,
/// line and column where the fault is in the CSV, never a panic.
#[test]
fn malformed_datasets_give_the_expected_errors() {
    use taskrepair::domains::dataset::read_transitions;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed-datasets");
    let mut cases: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/malformed-datasets exists")
        .map(|e| e.expect("entry"))
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    cases.sort();
    assert!(cases.len() >= 20, "only {} cases", cases.len());
    let prefix = format!("{}/", dir.display());
    let run = |case: &str| -> String {
        let path = dir.join(case).join("transitions.csv");
        match std::panic::catch_unwind(|| read_transitions(&path)) {
            Ok(Ok(t)) => panic!("{case}: accepted with {} rows", t.rows.len()),
            Ok(Err(e)) => e.to_string().replace(&prefix, ""),
            Err(_) => panic!("{case}: the reader panicked"),
        }
    };
    let expected = expected_errors(&dir.join("errors.tsv"), "case", &cases, run);
    let mut failures = Vec::new();
    for (c, want) in &expected {
        let got = run(c);
        if &got != want {
            failures.push(format!("{c}\n  want: {want}\n  got:  {got}"));
        }
        // The command that reads datasets says the same, exits 1 and writes nothing.
        let o = run_in(&dir, &["learn", c, "-o", "out.tmp"], LIMIT);
        let got = single_error(&o, &format!("learn {c}"));
        if &got != want {
            failures.push(format!("learn {c}\n  want: {want}\n  got:  {got}"));
        }
    }
    assert!(
        !dir.join("out.tmp").exists(),
        "learn wrote a file for bad input"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
