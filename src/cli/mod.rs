//! The command line: argument parsing (clap), human and JSON output, exit codes.

/// Runs the command line and returns the process exit code.
pub fn main() -> i32 {
    0
}
