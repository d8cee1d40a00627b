//! Reading `.slugsin`, Slugs' own prefix format.
//!
//! Each formula line is a prefix formula over `| & ^ !`, `1`/`0` and variable names (a
//! trailing `'` selects the next-state copy), with Slugs' memo blocks `$ N e1 .. eN` (value:
//! the last entry) and `? k` (entry `k` of the innermost enclosing block). Names with `@`
//! (integer bits written by Slugs' compiler) are plain booleans here: `Spec::ints` stays
//! empty. Unlike Slugs, declarations may come after the formulas that use them. The
//! variable rules of Slugs are enforced: `[ENV_INIT]` only current inputs, `[SYS_INIT]` no
//! primes, `[ENV_TRANS]` no primed outputs.

use super::common::{check_tokens, check_use, empty_spec, parse_prefix, scan, split_tokens, Key};
use super::{Pos, Section, Spec, SpecError, SpecErrorKind};
use crate::logic::{FormulaArena, NodeId};

fn check_name(name: &str) -> Result<(), String> {
    if name.chars().any(char::is_whitespace) {
        return Err("names cannot contain spaces".into());
    }
    if name.contains('\'') {
        return Err("names cannot contain \"'\" (it marks the next-state copy)".into());
    }
    if ["|", "&", "!", "^", "$", "?", "1", "0"].contains(&name) {
        return Err("this is an operator or constant of the prefix format".into());
    }
    Ok(())
}

/// Parses `.slugsin` text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Spec, SpecError> {
    let sections = scan(text, file)?;
    let mut env = Vec::new();
    let mut sys = Vec::new();
    let mut seen: hashbrown::HashSet<String> = hashbrown::HashSet::new();
    for (key, lines) in &sections {
        let target = match key {
            Key::Std(Section::Input) => &mut env,
            Key::Std(Section::Output) => &mut sys,
            _ => continue,
        };
        for l in lines {
            let pos = Pos {
                line: l.line,
                col: l.col,
            };
            check_name(&l.text).map_err(|why| {
                SpecError::at(file, pos, SpecErrorKind::BadName(l.text.clone(), why))
            })?;
            if !seen.insert(l.text.clone()) {
                return Err(SpecError::at(
                    file,
                    pos,
                    SpecErrorKind::DuplicateVariable(l.text.clone()),
                ));
            }
            target.push(l.text.clone());
        }
    }
    let mut spec = empty_spec(file, env, sys)?;
    for (key, lines) in &sections {
        if matches!(key, Key::Std(Section::Input | Section::Output)) {
            continue;
        }
        let mut out = Vec::with_capacity(lines.len());
        for l in lines {
            check_tokens(l, file)?;
            let toks = split_tokens(&l.text, l.col);
            let end_col = l.col + l.text.chars().count() as u32;
            let vocab = &spec.vocab;
            let mut resolve =
                |arena: &mut FormulaArena, name: &str| -> Result<NodeId, SpecErrorKind> {
                    let (base, primed) = match name.strip_suffix('\'') {
                        Some(b) => (b, true),
                        None => (name, false),
                    };
                    let v = vocab
                        .get(base)
                        .ok_or_else(|| SpecErrorKind::UndeclaredVariable(name.to_string()))?;
                    check_use(base, vocab.player(v), primed, key)?;
                    Ok(arena.var(v, primed))
                };
            let f = parse_prefix(&toks, end_col, &mut spec.arena, &mut resolve, file, l.line)?;
            out.push((
                f,
                Pos {
                    line: l.line,
                    col: l.col,
                },
            ));
        }
        key.store(&mut spec, out);
    }
    Ok(spec)
}
