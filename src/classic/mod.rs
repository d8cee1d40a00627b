//! Generators of classic GR(1) benchmark families, written as `.structuredslugs` text:
//! the Cinderella–Stepmother game (bounded buckets, integer variables), the AMBA AHB
//! arbiter and the generalised buffer GenBuf (Bloem, Jobstmann, Piterman, Pnueli,
//! Sa'ar, "Synthesis of Reactive(1) designs", JCSS 2012).
//!
//! Every instance is named by its parameters (`cinderella_n5_k2_c6_b4`, `amba_3`,
//! `genbuf_2`), and [`by_name`] turns a name back into its text, so a folder of
//! generated instances can be checked file by file against a fresh generation.
//! The generators only write text; reading it is `spec`'s business.

mod amba;
mod cinderella;
mod genbuf;

pub use amba::amba;
pub use cinderella::{cinderella, Cinderella};
pub use genbuf::genbuf;

/// A generated instance: its file stem and its `.structuredslugs` text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Instance {
    /// The file name without extension; [`by_name`] of it gives this instance back.
    pub name: String,
    /// The specification in Slugs' structured format.
    pub text: String,
}

/// Writes one section of a family's instance of size `n` (section writers drop
/// `writeln!`'s result: writing to a String cannot fail).
type SectionWriter = fn(&mut String, usize);

impl Instance {
    /// The instance `name` of size `n`, its text written by `sections` in turn.
    fn by_sections(name: String, n: usize, sections: &[SectionWriter]) -> Instance {
        let mut text = String::new();
        for write in sections {
            write(&mut text, n);
        }
        Instance { name, text }
    }
}

/// Why an instance cannot be generated.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum ClassicError {
    /// Parameters outside the family's range.
    #[error("{family}: {reason}")]
    BadParameters {
        /// The family.
        family: &'static str,
        /// What is wrong with the parameters.
        reason: String,
    },
    /// A name that is no instance of a known family.
    #[error("unknown instance name `{0}` (expected cinderella_nN_kK_cC_bB, amba_N or genbuf_N)")]
    UnknownName(String),
}

/// The families [`ladder`] knows.
pub const FAMILIES: &[&str] = &["cinderella", "amba", "genbuf"];

/// The instance a name stands for (the inverse of [`Instance::name`]).
pub fn by_name(name: &str) -> Result<Instance, ClassicError> {
    let unknown = || ClassicError::UnknownName(name.to_string());
    if let Some(rest) = name.strip_prefix("cinderella_") {
        let mut vals = [0usize; 4];
        let parts: Vec<&str> = rest.split('_').collect();
        if parts.len() != 4 {
            return Err(unknown());
        }
        for ((slot, part), tag) in vals.iter_mut().zip(&parts).zip(["n", "k", "c", "b"]) {
            *slot = part
                .strip_prefix(tag)
                .and_then(|d| d.parse().ok())
                .ok_or_else(unknown)?;
        }
        let [buckets, emptied, capacity, added] = vals;
        return cinderella(&Cinderella {
            buckets,
            emptied,
            capacity,
            added,
        });
    }
    let number = |prefix: &str| {
        name.strip_prefix(prefix)
            .and_then(|d| d.parse::<usize>().ok())
            .ok_or_else(unknown)
    };
    if name.starts_with("amba_") {
        return amba(number("amba_")?);
    }
    if name.starts_with("genbuf_") {
        return genbuf(number("genbuf_")?);
    }
    Err(unknown())
}

/// The size ladder of a family used in `benches/classic`: from instances Slugs solves
/// in well under a second to ones it needs seconds for.
pub fn ladder(family: &str) -> Result<Vec<Instance>, ClassicError> {
    let names: Vec<String> = match family {
        "cinderella" => cinderella::LADDER
            .iter()
            .map(|&(n, k, c, b)| format!("cinderella_n{n}_k{k}_c{c}_b{b}"))
            .collect(),
        "amba" => amba::LADDER.iter().map(|m| format!("amba_{m}")).collect(),
        "genbuf" => genbuf::LADDER
            .iter()
            .map(|m| format!("genbuf_{m}"))
            .collect(),
        other => return Err(ClassicError::UnknownName(other.to_string())),
    };
    names.iter().map(|n| by_name(n)).collect()
}

/// `x = v1 | x = v2 | …` over `values` (`FALSE` for none), for a one-line disjunction.
fn any_equal(var: &str, values: &[usize]) -> String {
    if values.is_empty() {
        return "FALSE".into();
    }
    values
        .iter()
        .map(|v| format!("{var} = {v}"))
        .collect::<Vec<_>>()
        .join(" | ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for family in FAMILIES {
            for inst in ladder(family).expect("ladder") {
                assert_eq!(by_name(&inst.name).expect("by name"), inst);
            }
        }
    }

    #[test]
    fn bad_names_are_refused() {
        for bad in [
            "",
            "amba_",
            "amba_x",
            "cinderella_n5_k2_c6",
            "foo_3",
            "genbuf_-1",
        ] {
            assert!(by_name(bad).is_err(), "{bad}");
        }
        assert!(matches!(
            by_name("amba_1"),
            Err(ClassicError::BadParameters { .. })
        ));
    }
}
