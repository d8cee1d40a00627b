//! Running Slugs as a reference: compile a `.structuredslugs` with Slugs' Python
//! `compiler.py` to a temporary `.slugsin`, run the `slugs` binary on it as a child
//! process with a timeout (killed when over it), read its answer from the output and
//! measure the wall clock of the Slugs run alone (compiling is not counted).
//!
//! Configured by the environment: `SLUGS` (the binary) and `SLUGS_COMPILER` (the path of
//! `tools/StructuredSlugsParser/compiler.py`); `PYTHON` overrides `python3`.

use super::output::TempFile;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Where Slugs and its compiler are.
#[derive(Clone, Debug)]
pub struct SlugsRunner {
    /// The `slugs` binary.
    pub slugs: PathBuf,
    /// Slugs' `compiler.py` (for `.structuredslugs`).
    pub compiler: PathBuf,
    /// The Python interpreter that runs the compiler.
    pub python: PathBuf,
}

/// What a Slugs run said.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SlugsOutcome {
    /// `RESULT: Specification is realizable.`
    Realizable,
    /// `RESULT: Specification is unrealizable.`
    Unrealizable,
    /// Killed after the timeout.
    Timeout,
    /// Compiling or running failed, or no answer was printed; the message says why.
    Failed(String),
}

impl SlugsOutcome {
    /// `realizable`, `unrealizable`, `timeout` or `error`.
    pub fn as_str(&self) -> &'static str {
        match self {
            SlugsOutcome::Realizable => "realizable",
            SlugsOutcome::Unrealizable => "unrealizable",
            SlugsOutcome::Timeout => "timeout",
            SlugsOutcome::Failed(_) => "error",
        }
    }

    /// The answer, when Slugs gave one.
    pub fn realizable(&self) -> Option<bool> {
        match self {
            SlugsOutcome::Realizable => Some(true),
            SlugsOutcome::Unrealizable => Some(false),
            _ => None,
        }
    }
}

/// One Slugs run: its outcome and the wall-clock seconds of the `slugs` process (the
/// timeout itself when it was killed).
#[derive(Clone, Debug)]
pub struct SlugsRun {
    /// What Slugs said.
    pub outcome: SlugsOutcome,
    /// Wall-clock seconds of the Slugs run, compiling excluded.
    pub seconds: f64,
    /// Peak resident memory of the `slugs` process in KiB, sampled (`VmHWM` of its
    /// `/proc` status) every 1–10 ms while it runs; none where `/proc` lacks it.
    pub peak_kib: Option<u64>,
}

/// `VmHWM` of a running process in KiB (none once it has exited, or without `/proc`).
fn peak_kib_of(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// What [`run_with_timeout`] gives: the exit status (none when killed), the elapsed
/// time and the largest peak RSS sampled.
type Waited = (Option<ExitStatus>, Duration, Option<u64>);

/// Runs `cmd` with stdout discarded and stderr to `stderr_file`, waiting at most
/// `timeout`, sampling the child's peak RSS.
fn run_with_timeout(
    mut cmd: Command,
    stdout: Stdio,
    stderr_file: &Path,
    timeout: Duration,
) -> std::io::Result<Waited> {
    let err = File::create(stderr_file)?;
    cmd.stdin(Stdio::null()).stdout(stdout).stderr(err);
    let start = Instant::now();
    let mut child: Child = cmd.spawn()?;
    let mut peak: Option<u64> = None;
    loop {
        // Sampled before reaping: a reaped child's status is gone.
        peak = peak.max(peak_kib_of(child.id()));
        if let Some(status) = child.try_wait()? {
            return Ok((Some(status), start.elapsed(), peak));
        }
        let elapsed = start.elapsed();
        if elapsed >= timeout {
            let _ = child.kill();
            let _ = child.wait();
            return Ok((None, elapsed, peak));
        }
        // Fine polling early (short runs are measured to the millisecond), coarser later.
        let pause = if elapsed < Duration::from_secs(1) {
            Duration::from_millis(1)
        } else {
            Duration::from_millis(10)
        };
        std::thread::sleep(pause.min(timeout - elapsed));
    }
}

/// The last non-empty line of a file, for error messages.
fn last_line(path: &Path) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| {
            t.lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .map(str::to_string)
        })
        .unwrap_or_default()
}

/// Reads Slugs' answer from its output.
pub fn parse_answer(output: &str) -> Option<bool> {
    if output.contains("Specification is unrealizable") {
        Some(false)
    } else if output.contains("Specification is realizable") {
        Some(true)
    } else {
        None
    }
}

impl SlugsRunner {
    /// The runner configured by `SLUGS` and `SLUGS_COMPILER`, when both are set.
    pub fn from_env() -> Option<SlugsRunner> {
        let slugs = std::env::var_os("SLUGS").filter(|s| !s.is_empty())?;
        let compiler = std::env::var_os("SLUGS_COMPILER").filter(|s| !s.is_empty())?;
        let python = std::env::var_os("PYTHON")
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "python3".into());
        Some(SlugsRunner {
            slugs: slugs.into(),
            compiler: compiler.into(),
            python: python.into(),
        })
    }

    /// Solves `spec` with Slugs (with `--sysInitRoboticsSemantics` when `robotics`).
    /// A `.slugsin` is given to Slugs as it is; anything else is compiled first (its
    /// time is not counted; the compiler is killed after `timeout` or 60 s, whichever is
    /// longer, so that a short Slugs timeout still leaves time to compile).
    pub fn run(&self, spec: &Path, robotics: bool, timeout: Duration) -> SlugsRun {
        let failed = |msg: String| SlugsRun {
            outcome: SlugsOutcome::Failed(msg),
            seconds: 0.0,
            peak_kib: None,
        };
        let log = TempFile::new(".stderr");
        let compiled = TempFile::new(".slugsin");
        let input: &Path = if spec.extension().and_then(|e| e.to_str()) == Some("slugsin") {
            spec
        } else {
            let out = match File::create(compiled.path()) {
                Ok(f) => f,
                Err(e) => return failed(format!("cannot create a temporary file: {e}")),
            };
            let mut cmd = Command::new(&self.python);
            cmd.arg(&self.compiler).arg(spec);
            let compile_limit = timeout.max(Duration::from_secs(60));
            match run_with_timeout(cmd, Stdio::from(out), log.path(), compile_limit) {
                Ok((Some(s), _, _)) if s.success() => compiled.path(),
                Ok((Some(s), _, _)) => {
                    return failed(format!(
                        "compiler.py failed ({s}): {}",
                        last_line(log.path())
                    ))
                }
                Ok((None, _, _)) => return failed("compiler.py timed out".to_string()),
                Err(e) => {
                    return failed(format!(
                        "cannot run {} {}: {e}",
                        self.python.display(),
                        self.compiler.display()
                    ))
                }
            }
        };
        let mut cmd = Command::new(&self.slugs);
        if robotics {
            cmd.arg("--sysInitRoboticsSemantics");
        }
        cmd.arg(input);
        match run_with_timeout(cmd, Stdio::null(), log.path(), timeout) {
            Err(e) => failed(format!("cannot run {}: {e}", self.slugs.display())),
            Ok((None, elapsed, peak_kib)) => SlugsRun {
                outcome: SlugsOutcome::Timeout,
                seconds: elapsed.as_secs_f64(),
                peak_kib,
            },
            Ok((Some(status), elapsed, peak_kib)) => {
                let text = std::fs::read_to_string(log.path()).unwrap_or_default();
                let outcome = match parse_answer(&text) {
                    Some(true) => SlugsOutcome::Realizable,
                    Some(false) => SlugsOutcome::Unrealizable,
                    None => SlugsOutcome::Failed(format!(
                        "slugs gave no answer ({status}): {}",
                        last_line(log.path())
                    )),
                };
                SlugsRun {
                    outcome,
                    seconds: elapsed.as_secs_f64(),
                    peak_kib,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_are_read() {
        assert_eq!(
            parse_answer("SLUGS: ...\nRESULT: Specification is realizable.\n"),
            Some(true)
        );
        assert_eq!(
            parse_answer("RESULT: Specification is unrealizable.\n"),
            Some(false)
        );
        assert_eq!(parse_answer("Error: bad input"), None);
    }

    #[test]
    fn timeout_kills() {
        let log = TempFile::new(".log");
        let mut cmd = Command::new("sleep");
        cmd.arg("5");
        let (status, elapsed, _) =
            run_with_timeout(cmd, Stdio::null(), log.path(), Duration::from_millis(100)).unwrap();
        assert!(status.is_none());
        assert!(elapsed < Duration::from_secs(2));
    }

    #[test]
    fn peak_memory_is_sampled_where_proc_exists() {
        let log = TempFile::new(".log");
        let mut cmd = Command::new("sleep");
        cmd.arg("0.2");
        let (status, _, peak) =
            run_with_timeout(cmd, Stdio::null(), log.path(), Duration::from_secs(5)).unwrap();
        assert!(status.is_some_and(|s| s.success()));
        if Path::new("/proc/self/status").exists() {
            assert!(peak.is_some_and(|k| k > 0), "no peak sampled: {peak:?}");
        }
    }
}
