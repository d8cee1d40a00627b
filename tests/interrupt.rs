//! Long commands stopped midway keep what they reported: `bench --jsonl FILE`
//! interrupted by SIGINT or killed by SIGKILL leaves a file of complete JSON lines
//! holding every row it had printed; `--time-limit` ends a run with exit code 3 and the
//! finished rows kept; the state, memory and time limits of `synth` exit with 3;
//! `repair --jsonl FILE` interrupted keeps every verified suggestion it wrote.

use std::io::{BufRead, BufReader};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

extern "C" {
    /// POSIX `kill(2)`, from the C library std already links.
    fn kill(pid: i32, sig: i32) -> i32;
    /// POSIX `signal(2)`: sets a signal's disposition (here only back to the default).
    fn signal(sig: i32, handler: usize) -> usize;
}

/// `SIG_DFL`, the default disposition.
const SIG_DFL: usize = 0;

const SIGINT: i32 = 2;
const SIGKILL: i32 = 9;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_taskrepair"));
    c.env_remove("SLUGS");
    // A test run started in the background of a shell without job control inherits
    // SIGINT ignored, and so would the child: give it the default back, so that the
    // SIGINT tests test the program, not how the suite was launched.
    // SAFETY: signal(2) is async-signal-safe, the only kind of call allowed between
    // fork and exec.
    unsafe {
        c.pre_exec(|| {
            signal(SIGINT, SIG_DFL);
            Ok(())
        });
    }
    c
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("datasets/examples")
        .join(name)
}

/// A realizable spec that takes some tens of milliseconds: 8 free inputs (256 moves per
/// state, 512 states), the output copies one of them.
fn medium_spec() -> String {
    let mut s = String::from("[INPUT]\n");
    for i in 0..8 {
        s.push_str(&format!("a{i}\n"));
    }
    s.push_str("[OUTPUT]\nb\n[SYS_TRANS]\nb' <-> a0'\n[ENV_LIVENESS]\na0\n[SYS_LIVENESS]\nb\n");
    s
}

/// A folder with `n` copies of [`medium_spec`].
fn many_specs(test: &str, n: usize) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskrepair-int-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("specs")).unwrap();
    let spec = medium_spec();
    for i in 0..n {
        std::fs::write(dir.join(format!("specs/s{i:04}.structuredslugs")), &spec).unwrap();
    }
    dir
}

/// Every line of a JSON-lines file, parsed; panics on a partial or invalid line.
fn read_jsonl(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).expect("jsonl file");
    assert!(
        text.is_empty() || text.ends_with('\n'),
        "the last line is incomplete: {:?}",
        &text[text.len().saturating_sub(200)..]
    );
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("invalid line {l:?}: {e}")))
        .collect()
}

/// Starts `bench --json --jsonl FILE` on many specs, waits for `before` rows on stdout,
/// sends `signal`, and checks the file against what was printed.
fn interrupt_bench(test: &str, signal: i32) {
    let n = 200;
    let dir = many_specs(test, n);
    let file = dir.join("rows.jsonl");
    let mut child = bin()
        .args(["bench", "--json", "--jsonl"])
        .arg(&file)
        .arg(dir.join("specs"))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start bench");
    let mut out = BufReader::new(child.stdout.take().expect("piped"));
    let mut printed: Vec<serde_json::Value> = Vec::new();
    let before = 5;
    let start = Instant::now();
    let mut line = String::new();
    while printed.len() < before {
        line.clear();
        let read = out.read_line(&mut line).expect("read stdout");
        assert!(read > 0, "bench ended after {} rows", printed.len());
        printed.push(serde_json::from_str(&line).expect("a JSON row"));
        assert!(start.elapsed() < Duration::from_secs(60), "bench too slow");
    }
    // Every row printed so far is in the file already (the file is written first).
    let early = read_jsonl(&file);
    assert!(early.len() >= printed.len());
    assert_eq!(&early[..printed.len()], &printed[..]);

    // SAFETY: kill(2) on the child's pid, which we own and have not reaped yet.
    let r = unsafe { kill(child.id() as i32, signal) };
    assert_eq!(r, 0, "kill failed");
    // Rows printed after the signal was sent (before it arrived) count as reported too.
    loop {
        line.clear();
        match out.read_line(&mut line) {
            Ok(0) | Err(_) => break,
            Ok(_) => printed.push(serde_json::from_str(&line).expect("a JSON row")),
        }
    }
    let status = child.wait().expect("wait");
    assert_eq!(
        status.signal(),
        Some(signal),
        "stopped by the signal: {status:?}"
    );
    let rows = read_jsonl(&file);
    assert!(
        rows.len() < n,
        "the run was interrupted midway ({} rows)",
        rows.len()
    );
    assert!(
        rows.len() >= printed.len(),
        "{} rows in the file, {} printed",
        rows.len(),
        printed.len()
    );
    assert_eq!(
        &rows[..printed.len()],
        &printed[..],
        "the file holds every printed row, in order"
    );
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["spec"], format!("s{i:04}.structuredslugs"));
        assert_eq!(r["answer"], "realizable");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `cmd --time-limit 1 --jsonl FILE` on `n` random specs (more than fit in the
/// limit): it must exit 3 with the time-limit message, having written some but not all
/// rows. Returns the rows, the output and the scratch folder (to remove).
fn time_limited(cmd: &str, test: &str, n: usize) -> (Vec<serde_json::Value>, Output, PathBuf) {
    let dir = many_specs(test, n);
    let file = dir.join("rows.jsonl");
    let o = bin()
        .args([cmd, "--time-limit", "1", "--jsonl"])
        .arg(&file)
        .arg(dir.join("specs"))
        .output()
        .expect("run the command");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("error: time limit reached (--time-limit 1)"),
        "{err}"
    );
    let rows = read_jsonl(&file);
    assert!(!rows.is_empty() && rows.len() < n, "{} rows", rows.len());
    (rows, o, dir)
}

#[test]
fn bench_jsonl_survives_sigint() {
    interrupt_bench("sigint", SIGINT);
}

#[test]
fn bench_jsonl_survives_sigkill() {
    interrupt_bench("sigkill", SIGKILL);
}

#[test]
fn bench_time_limit_keeps_finished_rows() {
    let (rows, o, dir) = time_limited("bench", "timelimit", 200);
    // Every row but possibly the last (cut by the limit) is a finished answer.
    for r in &rows[..rows.len() - 1] {
        assert_eq!(r["answer"], "realizable", "{r}");
    }
    let last = &rows[rows.len() - 1]["answer"];
    assert!(last == "realizable" || last == "time limit", "{last}");
    // The table on stdout has the header and one line per row.
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(table.lines().count(), rows.len() + 1, "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn synth_limits_exit_3_with_a_message() {
    let p = example("pickplace_2x3.structuredslugs");
    for (args, want) in [
        (vec!["--max-states", "3"], "state limit reached"),
        (vec!["--max-memory", "0"], "memory limit reached"),
    ] {
        let o = bin().arg("synth").arg(&p).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {err}");
        assert!(
            err.starts_with(&format!("error: {want}")),
            "{args:?}: {err}"
        );
        assert!(o.stdout.is_empty());
    }
    // A generous time limit changes nothing.
    let o = bin()
        .arg("synth")
        .arg(&p)
        .args(["--time-limit", "600"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(10),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A spec whose exploration takes far longer than a second: 40 free inputs, so 2^40
/// environment moves from the first state (the state limit is raised out of the way).
const HUGE: &str = "[INPUT]\na0\na1\na2\na3\na4\na5\na6\na7\na8\na9\nb0\nb1\nb2\nb3\nb4\nb5\nb6\nb7\nb8\nb9\nc0\nc1\nc2\nc3\nc4\nc5\nc6\nc7\nc8\nc9\nd0\nd1\nd2\nd3\nd4\nd5\nd6\nd7\nd8\nd9\n[OUTPUT]\no\n[SYS_TRANS]\no' <-> a0'\n";

#[test]
fn synth_time_limit_stops_exploration() {
    let dir = std::env::temp_dir().join(format!("taskrepair-int-{}-synth", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("huge.structuredslugs");
    std::fs::write(&p, HUGE).unwrap();
    let t = Instant::now();
    let o = bin()
        .arg("synth")
        .arg(&p)
        .args([
            "--time-limit",
            "0.5",
            "--max-states",
            "1000000000000",
            "--max-memory",
            "100000000",
        ])
        .output()
        .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.starts_with("error: time limit reached while "), "{err}");
    assert!(err.contains("(limit --time-limit 0.5)"), "{err}");
    assert!(secs < 5.0, "stopped after {secs} s");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Polls `path` until it holds at least `n` complete lines (or a minute passed).
fn wait_for_lines(path: &Path, n: usize) {
    let start = Instant::now();
    loop {
        let lines = std::fs::read_to_string(path)
            .map(|t| t.matches('\n').count())
            .unwrap_or(0);
        if lines >= n {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "fuzz too slow");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Checks the lines of a fuzz stream: specs numbered 0, 1, ... from `seed`, each a
/// finished comparison of both solvers.
fn check_fuzz_lines(rows: &[serde_json::Value], seed: u64) {
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r["k"], k as u64, "{r}");
        assert_eq!(r["seed"], seed + k as u64, "{r}");
        let status = r["status"].as_str().expect("a status");
        assert!(status == "agree" || status == "time limit", "{r}");
        if status == "agree" {
            for sem in ["slugs", "robotics"] {
                let a = &r["answers"][sem];
                assert_eq!(a["explicit"], a["bdd"], "{r}");
                let ans = a["explicit"].as_str().expect("an answer");
                assert!(ans == "realizable" || ans == "unrealizable", "{r}");
            }
        }
    }
}

/// Starts a long `fuzz --jsonl FILE`, waits for some lines, sends `signal` and checks
/// that the file holds only complete, valid lines.
fn interrupt_fuzz(test: &str, signal: i32) {
    let dir = std::env::temp_dir().join(format!("taskrepair-int-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("fuzz.jsonl");
    let mut child = bin()
        .args([
            "fuzz",
            "--count",
            "100000000",
            "--seed",
            "11",
            "--max-vars",
            "8",
        ])
        .arg("--jsonl")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("failures"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start fuzz");
    wait_for_lines(&file, 30);
    // SAFETY: kill(2) on the child's pid, which we own and have not reaped yet.
    let r = unsafe { kill(child.id() as i32, signal) };
    assert_eq!(r, 0, "kill failed");
    let status = child.wait().expect("wait");
    assert_eq!(status.signal(), Some(signal), "{status:?}");
    let rows = read_jsonl(&file);
    assert!(rows.len() >= 30, "{} lines", rows.len());
    check_fuzz_lines(&rows, 11);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fuzz_jsonl_survives_sigint() {
    interrupt_fuzz("fuzz-sigint", SIGINT);
}

#[test]
fn fuzz_jsonl_survives_sigkill() {
    interrupt_fuzz("fuzz-sigkill", SIGKILL);
}

#[test]
fn fuzz_time_limit_keeps_its_lines_and_exits_3() {
    let dir = std::env::temp_dir().join(format!("taskrepair-int-{}-fuzz-tl", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("fuzz.jsonl");
    let t = Instant::now();
    let o = bin()
        .args([
            "fuzz",
            "--count",
            "100000000",
            "--seed",
            "5",
            "--time-limit",
            "1",
        ])
        .arg("--jsonl")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("failures"))
        .output()
        .expect("run fuzz");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("error: time limit reached (--time-limit 1)"),
        "{err}"
    );
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    let rows = read_jsonl(&file);
    assert!(!rows.is_empty(), "no line in a second");
    check_fuzz_lines(&rows, 5);
    // stdout's summary counts the finished specs.
    let out = String::from_utf8_lossy(&o.stdout);
    let finished = rows.iter().filter(|r| r["status"] == "agree").count();
    assert!(
        out.starts_with(&format!("{finished} of 100000000 random specs checked")),
        "{out} vs {finished}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_time_limit_keeps_finished_rows() {
    let (rows, o, dir) = time_limited("compare", "compare-tl", 200);
    for r in &rows[..rows.len() - 1] {
        for b in ["explicit", "bdd", "auto"] {
            assert_eq!(r["backends"][b]["answer"], "realizable", "{r}");
        }
        assert_eq!(r["agree"], "yes", "{r}");
    }
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(table.lines().count(), rows.len() + 1, "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bdd_limits_exit_3_with_a_message() {
    let p = example("pickplace_2x3.structuredslugs");
    let o = bin()
        .args(["synth", "--backend", "bdd", "--max-memory", "0"])
        .arg(&p)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.starts_with("error: memory limit reached: --max-memory 0 MiB"),
        "{err}"
    );
    let o = bin()
        .args(["synth", "--backend", "bdd", "--time-limit", "0.000001"])
        .arg(&p)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.starts_with("error: time limit reached while "), "{err}");
}

/// `repair --jsonl FILE` on the vials task (thousands of suggestions, minutes to verify
/// them all), interrupted by `signal` once some suggestions are in: every line in the
/// file is a complete, verified suggestion, numbered from 1 without a gap.
fn interrupt_repair(signal: i32) {
    let dir = std::env::temp_dir().join(format!(
        "taskrepair-int-{}-repair-{signal}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("suggestions.jsonl");
    let tasks = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/vials");
    let mut child = bin()
        .arg("repair")
        .arg(tasks.join("ground_truth.skills.json"))
        .arg(tasks.join("tasks/unreal6.structuredslugs"))
        .arg("--predicates")
        .arg(tasks.join("tasks/unreal6.predicates.json"))
        .args(["--max-new", "2", "--jsonl"])
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start repair");
    wait_for_lines(&file, 2);
    // SAFETY: kill(2) on the child's pid, which we own and have not reaped yet.
    let r = unsafe { kill(child.id() as i32, signal) };
    assert_eq!(r, 0, "kill failed");
    let status = child.wait().expect("wait");
    assert_eq!(status.signal(), Some(signal), "{status:?}");
    let rows = read_jsonl(&file);
    assert!(rows.len() >= 2, "{} lines", rows.len());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(
            r["kind"], "suggestion",
            "no summary of an interrupted run: {r}"
        );
        assert_eq!(r["index"], i + 1, "{r}");
        assert!(r["verified"]["checked_edges"].as_u64() > Some(0), "{r}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repair_jsonl_survives_sigint() {
    interrupt_repair(SIGINT);
}

#[test]
fn repair_jsonl_survives_sigkill() {
    interrupt_repair(SIGKILL);
}
