//! Writing output files: a regular file (or a new one) is written atomically, the text
//! going to a temporary file in the target's folder that is then renamed over it, so a
//! reader never sees half a file and an interrupted run leaves the old file in place. A
//! symbolic link is written through to its target (the link stays); a device, FIFO or
//! socket (`/dev/null`, `/dev/stdout`, a pipe) is written directly, never replaced; `-`
//! is standard output.

use super::CliError;
use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary path in `dir` for the file called `name`:
/// `.NAME.PID.N.tmp`, unique within this process.
fn temp_path(dir: &Path, name: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// The folder a file `path` is in (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Symbolic links followed at most this many times (as the kernel's own limit).
const MAX_LINKS: usize = 40;

/// Where writing to `path` goes: the end of its chain of symbolic links.
fn link_target(path: &Path) -> Result<PathBuf, CliError> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = fs::read_link(&at).map_err(|e| CliError::io(&at, e))?;
                at = match at.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(at),
        }
    }
    Err(CliError::Other(format!(
        "{}: more than {MAX_LINKS} symbolic links in a chain",
        path.display()
    )))
}

/// Writes `contents` to `path`: atomically when it is a regular file or does not exist
/// yet (temporary file in the same folder, flushed to disk, then renamed; on failure the
/// temporary file is removed and `path` is untouched), through the link when it is a
/// symbolic link, directly when it is a device, FIFO or socket. `-` is standard output.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    if path.as_os_str() == "-" {
        return write_stdout(contents);
    }
    let target = link_target(path)?;
    match fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(CliError::Other(format!(
            "{}: is a folder, not a file",
            path.display()
        ))),
        Ok(m) if !m.is_file() => OpenOptions::new()
            .write(true)
            .open(&target)
            .and_then(|mut f| f.write_all(contents).and_then(|_| f.flush()))
            .map_err(|e| CliError::io(path, e)),
        _ => replace_file(&target, contents).map_err(|e| match e {
            CliError::Io { source, .. } => CliError::io(path, source),
            other => other,
        }),
    }
}

/// Checks, before any long work, that `what` (e.g. "the strategy") can be written to
/// `path`: its folder exists, it is not a folder, a read-only file or one of `inputs`
/// (the files the same command reads; compared as files, through links).
pub fn check_output(path: &Path, what: &str, inputs: &[&Path]) -> Result<(), CliError> {
    if path.as_os_str() == "-" {
        return Ok(());
    }
    let refuse = |why: String| {
        Err(CliError::Other(format!(
            "cannot write {what} to {}: {why}",
            path.display()
        )))
    };
    let target = link_target(path)?;
    let meta = fs::metadata(&target);
    match &meta {
        Ok(m) if m.is_dir() => return refuse("it is a folder".into()),
        Ok(m) if m.is_file() && m.permissions().readonly() => {
            return refuse("the file is read-only".into())
        }
        _ => {}
    }
    // A regular or new file is replaced through a temporary file beside it: the
    // folder must exist and take a new file.
    if meta.as_ref().map_or(true, |m| m.is_file()) {
        let dir = folder_of(&target);
        if !dir.is_dir() {
            return refuse(format!("there is no folder {}", dir.display()));
        }
        let probe = temp_path(&dir, "probe");
        match OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(_) => {
                let _ = fs::remove_file(&probe);
            }
            Err(e) => {
                return refuse(format!(
                    "the folder {} does not take new files ({e})",
                    dir.display()
                ))
            }
        }
    }
    for input in inputs {
        if same_file(&target, input) {
            return refuse(format!(
                "it is an input of this command ({}); choose another file",
                input.display()
            ));
        }
    }
    Ok(())
}

/// Whether `a` and `b` are the same existing file (device and inode).
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (fs::metadata(a), fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.is_file() && x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Prints one line on standard output, flushed. Every command prints through this
/// (the `say!` macro of [`crate::cli`]), so a closed or full stdout (`| head`,
/// `> /dev/full`) ends the command with an error naming standard output, never a panic
/// as `println!` would.
pub fn say_line(args: std::fmt::Arguments<'_>) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush())
        .map_err(|e| CliError::io("<stdout>", e))
}

/// Writes `contents` to standard output.
fn write_stdout(contents: &[u8]) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(contents)
        .and_then(|_| out.flush())
        .map_err(|e| CliError::io("<stdout>", e))
}

/// The atomic replacement of the regular file (or new file) `path`.
fn replace_file(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    let name = path
        .file_name()
        .ok_or_else(|| CliError::Other(format!("{}: not a file name", path.display())))?
        .to_string_lossy()
        .into_owned();
    let dir = folder_of(path);
    let tmp = temp_path(&dir, &name);
    let result = (|| {
        let mut f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(CliError::io(path, e));
    }
    Ok(())
}

/// Writes `text` to `path` as [`write_atomic`] does, or to stdout when `path` is `None`.
pub fn write_or_stdout(path: Option<&Path>, text: &str) -> Result<(), CliError> {
    match path {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => write_stdout(text.as_bytes()),
    }
}

/// A file in the system's temporary folder, removed when dropped.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
}

impl TempFile {
    /// A new unique path (nothing is created yet) ending in `suffix`, e.g. `.slugsin`.
    pub fn new(suffix: &str) -> TempFile {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        TempFile {
            path: std::env::temp_dir()
                .join(format!("taskrepair-{}-{n}{suffix}", std::process::id())),
        }
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("taskrepair-out-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        assert!(write_atomic(&dir.join("missing/x"), b"x").is_err());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn links_are_written_through_and_devices_directly() {
        use std::os::unix::fs::{symlink, FileTypeExt};
        let dir = std::env::temp_dir().join(format!("taskrepair-out-l-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("sub")).unwrap();
        let target = dir.join("sub/real.json");
        fs::write(&target, "old").unwrap();
        // A relative link, and a link to that link.
        symlink("sub/real.json", dir.join("link.json")).unwrap();
        symlink(dir.join("link.json"), dir.join("link2.json")).unwrap();
        write_atomic(&dir.join("link2.json"), b"new").unwrap();
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        for l in ["link.json", "link2.json"] {
            let m = fs::symlink_metadata(dir.join(l)).unwrap();
            assert!(m.file_type().is_symlink(), "{l} is still a link");
        }
        // A dangling link creates its target.
        symlink("sub/fresh.json", dir.join("dangling.json")).unwrap();
        write_atomic(&dir.join("dangling.json"), b"x").unwrap();
        assert_eq!(fs::read_to_string(dir.join("sub/fresh.json")).unwrap(), "x");
        // A loop of links is an error, not a hang.
        symlink("loop_b", dir.join("loop_a")).unwrap();
        symlink("loop_a", dir.join("loop_b")).unwrap();
        assert!(write_atomic(&dir.join("loop_a"), b"x").is_err());
        // A folder is an error that says so.
        let e = write_atomic(&dir.join("sub"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a folder"), "{e}");
        // The null device is written, not replaced by a file.
        write_atomic(Path::new("/dev/null"), b"gone").unwrap();
        let m = fs::metadata("/dev/null").unwrap();
        assert!(
            m.file_type().is_char_device(),
            "/dev/null is still a device"
        );
        // No temporary file is left anywhere.
        let tmp = fs::read_dir(dir.join("sub"))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .ends_with(".tmp")
            })
            .count();
        assert_eq!(tmp, 0);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn outputs_are_checked_before_the_work() {
        use std::os::unix::fs::symlink;
        let dir = std::env::temp_dir().join(format!("taskrepair-out-c-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let input = dir.join("spec.structuredslugs");
        fs::write(&input, "[SYS_LIVENESS]\n1\n").unwrap();
        symlink(&input, dir.join("alias")).unwrap();
        let err = |p: &Path| {
            check_output(p, "the DOT", &[input.as_path()])
                .unwrap_err()
                .to_string()
        };
        assert!(err(&input).contains("is an input of this command"));
        assert!(err(&dir.join("alias")).contains("is an input of this command"));
        assert!(err(&dir).contains("it is a folder"));
        assert!(err(&dir.join("no/such/file")).contains("there is no folder"));
        assert!(err(&dir.join("no/such/file")).starts_with("cannot write the DOT to "));
        assert!(err(Path::new("/proc/x")).contains("does not take new files"));
        for ok in [
            dir.join("new.dot"),
            PathBuf::from("-"),
            PathBuf::from("/dev/null"),
        ] {
            check_output(&ok, "the DOT", &[input.as_path()]).unwrap();
        }
        fs::remove_dir_all(&dir).unwrap();
    }
}
