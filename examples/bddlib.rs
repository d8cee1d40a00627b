//! Times the BDD backend on each library: `cargo run --release --example bddlib -- SPEC...`.

use std::time::Instant;
use taskrepair::bdd::{solve_on, Library};
use taskrepair::game::SolveOptions;
use taskrepair::spec::Spec;

fn main() {
    for path in std::env::args().skip(1) {
        let spec = Spec::read_file(path.as_ref()).expect("readable spec");
        let libs: &[Library] = match std::env::var("TR_LIB").as_deref() {
            Ok("oxidd") => &[Library::Oxidd],
            Ok("biodivine") => &[Library::Biodivine],
            _ => &[Library::Oxidd, Library::Biodivine],
        };
        for &lib in libs {
            let t = Instant::now();
            let r = solve_on(lib, &spec, &SolveOptions::default());
            println!(
                "{path}\t{lib:?}\t{}\t{:.3}",
                r.map(|s| s.realizable.to_string())
                    .unwrap_or_else(|e| e.to_string()),
                t.elapsed().as_secs_f64()
            );
        }
    }
}
