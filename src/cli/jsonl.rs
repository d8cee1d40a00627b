//! Streaming results as JSON lines (`--jsonl FILE`): each result is serialized, then
//! written with one `write` call and flushed, so a run that is interrupted (Ctrl-C,
//! `kill`, even `kill -9`) leaves a file of complete lines holding every result it had
//! reported. Shared by every command that streams results (`bench` now; `fuzz` and
//! `repair` later).

use super::CliError;
use serde::Serialize;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A JSON-lines file opened for streaming.
#[derive(Debug)]
pub struct JsonlWriter {
    file: File,
    path: PathBuf,
    fsync: bool,
    lines: usize,
}

impl JsonlWriter {
    /// Creates (or truncates) `path`. With `fsync`, every line is also synced to disk
    /// (survives a power cut, at the cost of one disk round trip per line); without it
    /// a line is in the operating system's hands once written, which is enough to
    /// survive the process being killed.
    pub fn create(path: &Path, fsync: bool) -> Result<JsonlWriter, CliError> {
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(path)
            .map_err(|e| CliError::io(path, e))?;
        Ok(JsonlWriter {
            file,
            path: path.to_path_buf(),
            fsync,
            lines: 0,
        })
    }

    /// Writes `value` as one line. The line is built in memory first and handed to the
    /// file in a single `write_all` (no user-space buffer holds half a line), then
    /// flushed (and synced with `fsync`).
    pub fn write<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), CliError> {
        let mut line = serde_json::to_vec(value)
            .map_err(|e| CliError::Other(format!("{}: {e}", self.path.display())))?;
        line.push(b'\n');
        let io = |e: std::io::Error| CliError::io(&self.path, e);
        self.file.write_all(&line).map_err(io)?;
        self.file.flush().map_err(io)?;
        if self.fsync {
            self.file.sync_data().map_err(io)?;
        }
        self.lines += 1;
        Ok(())
    }

    /// Lines written so far.
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Opens `path` for streaming when given (the `--jsonl` option of a command).
pub fn open(
    path: Option<&Path>,
    fsync: bool,
    inputs: &[&Path],
) -> Result<Option<JsonlWriter>, CliError> {
    if let Some(p) = path {
        super::output::check_output(p, "the JSON lines", inputs)?;
    }
    path.map(|p| JsonlWriter::create(p, fsync)).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_complete_json() {
        let dir = std::env::temp_dir().join(format!("taskrepair-jsonl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("out.jsonl");
        let mut w = JsonlWriter::create(&p, true).unwrap();
        w.write(&serde_json::json!({"a": 1, "text": "line\nbreak"}))
            .unwrap();
        w.write(&serde_json::json!([f64::NAN, 2.5])).unwrap();
        assert_eq!(w.lines(), 2);
        let text = std::fs::read_to_string(&p).unwrap();
        let rows: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0]["text"], "line\nbreak");
        assert!(rows[1][0].is_null(), "NaN is written as null");
        // Re-creating truncates.
        let w = JsonlWriter::create(&p, false).unwrap();
        assert_eq!(w.lines(), 0);
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
