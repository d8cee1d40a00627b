//! The `taskrepair` command: a thin front over the library's `cli` module.

fn main() {
    std::process::exit(taskrepair::cli::main());
}
