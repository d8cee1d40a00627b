//! Pieces shared by both readers: splitting a file into sections, Slugs' prefix formula
//! syntax (with `$`/`?` memo blocks, parsed without recursion), the section rules Slugs
//! enforces, and the bit-level integer circuits (adders, comparators).

use super::{ExtraSection, Line, Origin, Pos, Section, Spec, SpecError, SpecErrorKind};
use crate::logic::{FormulaArena, NodeId, Player, FALSE, TRUE};

/// The extra sections of the repair fork that are read and kept (not sent to Slugs).
pub(crate) const EXTRA_HEADERS: [&str; 2] = ["[CHANGE_CONS]", "[NOT_ALLOWED_REPAIR]"];

/// Which section a line belongs to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Key {
    /// One of the standard sections.
    Std(Section),
    /// One of [`EXTRA_HEADERS`].
    Extra(String),
}

impl Key {
    /// Appends formulas read from source lines to this section of `spec`.
    pub(crate) fn store(&self, spec: &mut Spec, formulas: Vec<(NodeId, Pos)>) {
        let lines: Vec<Line> = formulas
            .into_iter()
            .map(|(formula, pos)| Line {
                formula,
                origin: Origin::Source(pos),
            })
            .collect();
        match self {
            Key::Std(s) => spec.section_mut(*s).extend(lines),
            Key::Extra(h) => spec.extra.push(ExtraSection {
                header: h.clone(),
                lines,
            }),
        }
    }
}

/// One non-blank, non-comment line: its number, the column of its first character and its
/// text (trimmed, trailing `# comment` removed).
#[derive(Clone, Debug)]
pub(crate) struct RawLine {
    pub line: u32,
    pub col: u32,
    pub text: String,
}

/// The lines of a file grouped by section (repeated headers continue a section), in
/// order of first appearance. A leading byte-order mark (Windows editors write one) is
/// skipped; a file without any section header is an error.
pub(crate) fn scan(text: &str, file: &str) -> Result<Vec<(Key, Vec<RawLine>)>, SpecError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out: Vec<(Key, Vec<RawLine>)> = Vec::new();
    let mut current: Option<usize> = None;
    for (i, raw) in lines(text).enumerate() {
        let line = i as u32 + 1;
        let no_comment = match raw.find('#') {
            Some(p) => &raw[..p],
            None => raw,
        };
        let lead = no_comment.len() - no_comment.trim_start().len();
        let body = no_comment.trim();
        if body.is_empty() {
            continue;
        }
        let col = no_comment[..lead].chars().count() as u32 + 1;
        let pos = Pos { line, col };
        if body.starts_with('[') {
            let key = if let Some(s) = Section::from_header(body) {
                Key::Std(s)
            } else if EXTRA_HEADERS.contains(&body) {
                Key::Extra(body.to_string())
            } else {
                return Err(SpecError::at(
                    file,
                    pos,
                    SpecErrorKind::UnknownSection(body.to_string()),
                ));
            };
            current = Some(match out.iter().position(|(k, _)| *k == key) {
                Some(p) => p,
                None => {
                    out.push((key, Vec::new()));
                    out.len() - 1
                }
            });
            continue;
        }
        match current {
            None => {
                return Err(SpecError::at(
                    file,
                    pos,
                    SpecErrorKind::OutsideSection(body.to_string()),
                ))
            }
            Some(c) => out[c].1.push(RawLine {
                line,
                col,
                text: body.to_string(),
            }),
        }
    }
    if out.is_empty() {
        return Err(SpecError {
            file: file.to_string(),
            pos: None,
            kind: SpecErrorKind::NoSections,
        });
    }
    Ok(out)
}

/// The lines of `text`, ended by `\n`, `\r\n` or a lone `\r` (old Mac files; Python's
/// universal newlines, and so Slugs' compiler, accept all three). No final empty line.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = &str> {
    let b = text.as_bytes();
    let mut start = 0;
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < b.len() {
            match b[i] {
                b'\n' | b'\r' => {
                    let line = &text[start..i];
                    i += if b[i] == b'\r' && b.get(i + 1) == Some(&b'\n') {
                        2
                    } else {
                        1
                    };
                    start = i;
                    return Some(line);
                }
                _ => i += 1,
            }
        }
        if start < b.len() {
            let line = &text[start..];
            start = b.len();
            return Some(line);
        }
        None
    })
}

/// Checks the variable rules Slugs applies per section: no primes in `*_INIT`, no outputs
/// in `[ENV_INIT]`, no primed outputs in `[ENV_TRANS]`. `name` is the name as shown.
pub(crate) fn check_use(
    name: &str,
    player: Player,
    primed: bool,
    key: &Key,
) -> Result<(), SpecErrorKind> {
    let Key::Std(s) = key else { return Ok(()) };
    let header = s.header().to_string();
    if primed && !s.allows_primes() {
        return Err(SpecErrorKind::PrimeNotAllowed(format!("{name}'"), header));
    }
    if *s == Section::EnvInit && player == Player::Sys {
        return Err(SpecErrorKind::NotAllowed(
            format!("output variable '{name}'"),
            header,
        ));
    }
    if matches!(s, Section::EnvTrans | Section::EnvTransHard) && primed && player == Player::Sys {
        return Err(SpecErrorKind::NotAllowed(
            format!("primed output variable '{name}''"),
            header,
        ));
    }
    Ok(())
}

/// Refuses a line with more than [`super::MAX_LINE_TOKENS`] whitespace-separated
/// tokens before any token is stored (counting allocates nothing).
pub(crate) fn check_tokens(l: &RawLine, file: &str) -> Result<(), SpecError> {
    if l.text
        .split_whitespace()
        .nth(super::MAX_LINE_TOKENS)
        .is_some()
    {
        return Err(SpecError::at(
            file,
            Pos {
                line: l.line,
                col: l.col,
            },
            SpecErrorKind::LineTooLong(super::MAX_LINE_TOKENS),
        ));
    }
    Ok(())
}

/// A whitespace-separated token and its 1-based column.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tok<'a> {
    pub text: &'a str,
    pub col: u32,
}

/// Splits `text` (starting at column `col0`) into whitespace-separated tokens.
pub(crate) fn split_tokens(text: &str, col0: u32) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    let mut start: Option<(usize, u32)> = None;
    for (col, (b, c)) in (col0..).zip(text.char_indices()) {
        if c.is_whitespace() {
            if let Some((s, sc)) = start.take() {
                out.push(Tok {
                    text: &text[s..b],
                    col: sc,
                });
            }
        } else if start.is_none() {
            start = Some((b, col));
        }
    }
    if let Some((s, sc)) = start {
        out.push(Tok {
            text: &text[s..],
            col: sc,
        });
    }
    out
}

/// Resolves a name token (possibly primed) to a formula, or fails with an error kind.
pub(crate) type Resolver<'r> =
    dyn FnMut(&mut FormulaArena, &str) -> Result<NodeId, SpecErrorKind> + 'r;

enum Frame {
    Not,
    Bin(u8, Option<NodeId>),
    Memo(usize, Vec<NodeId>),
}

/// Parses one prefix (slugsin) formula, with Slugs' `$ N e1 .. eN` blocks (value: the last
/// entry) and `? k` (entry `k` of the innermost enclosing block, which must be complete).
/// Uses an explicit stack, so any nesting depth is fine.
pub(crate) fn parse_prefix(
    toks: &[Tok<'_>],
    end_col: u32,
    arena: &mut FormulaArena,
    resolve: &mut Resolver<'_>,
    file: &str,
    line: u32,
) -> Result<NodeId, SpecError> {
    let err = |col: u32, kind: SpecErrorKind| SpecError::at(file, Pos { line, col }, kind);
    let number = |i: usize, after: &str| -> Result<usize, SpecError> {
        match toks.get(i) {
            Some(t) if !t.text.is_empty() && t.text.bytes().all(|b| b.is_ascii_digit()) => {
                t.text.parse::<usize>().map_err(|_| {
                    err(
                        t.col,
                        SpecErrorKind::Unexpected {
                            found: format!("'{}'", t.text),
                            expected: format!("a smaller number after '{after}'"),
                        },
                    )
                })
            }
            Some(t) => Err(err(
                t.col,
                SpecErrorKind::Unexpected {
                    found: format!("'{}'", t.text),
                    expected: format!("a number after '{after}'"),
                },
            )),
            None => Err(err(
                end_col,
                SpecErrorKind::Unexpected {
                    found: "end of line".into(),
                    expected: format!("a number after '{after}'"),
                },
            )),
        }
    };
    let mut stack: Vec<Frame> = Vec::new();
    let mut root: Option<NodeId> = None;
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i];
        if arena.len() > super::MAX_FORMULA_NODES {
            return Err(err(
                t.col,
                SpecErrorKind::TooManyNodes(super::MAX_FORMULA_NODES),
            ));
        }
        if root.is_some() {
            return Err(err(
                t.col,
                SpecErrorKind::Unexpected {
                    found: format!("'{}'", t.text),
                    expected: "end of line (the formula is already complete)".into(),
                },
            ));
        }
        let mut val = match t.text {
            "|" => {
                stack.push(Frame::Bin(b'|', None));
                None
            }
            "&" => {
                stack.push(Frame::Bin(b'&', None));
                None
            }
            "^" => {
                stack.push(Frame::Bin(b'^', None));
                None
            }
            "!" => {
                stack.push(Frame::Not);
                None
            }
            "1" => Some(TRUE),
            "0" => Some(FALSE),
            "$" => {
                let n = number(i + 1, "$")?;
                if n == 0 {
                    return Err(err(
                        toks[i + 1].col,
                        SpecErrorKind::Unexpected {
                            found: "'0'".into(),
                            expected: "a memo block size of at least 1".into(),
                        },
                    ));
                }
                i += 1;
                stack.push(Frame::Memo(n, Vec::new()));
                None
            }
            "?" => {
                let k = number(i + 1, "?")?;
                i += 1;
                let memo = stack.iter().rev().find_map(|f| match f {
                    Frame::Memo(_, e) => Some(e),
                    _ => None,
                });
                match memo.and_then(|e| e.get(k)) {
                    Some(&v) => Some(v),
                    None => return Err(err(t.col, SpecErrorKind::BadMemoReference(k))),
                }
            }
            name => Some(resolve(arena, name).map_err(|k| err(t.col, k))?),
        };
        while let Some(v) = val.take() {
            match stack.last_mut() {
                None => root = Some(v),
                Some(Frame::Not) => {
                    stack.pop();
                    val = Some(arena.not(v));
                }
                Some(Frame::Bin(_, first @ None)) => *first = Some(v),
                Some(Frame::Bin(op, Some(a))) => {
                    let (op, a) = (*op, *a);
                    stack.pop();
                    val = Some(match op {
                        b'|' => arena.or2(a, v),
                        b'&' => arena.and2(a, v),
                        _ => arena.xor(a, v),
                    });
                }
                Some(Frame::Memo(n, entries)) => {
                    entries.push(v);
                    if entries.len() == *n {
                        stack.pop();
                        val = Some(v);
                    }
                }
            }
        }
        i += 1;
    }
    root.ok_or_else(|| {
        err(
            end_col,
            SpecErrorKind::Unexpected {
                found: "end of line".into(),
                expected: "an operand (the prefix formula is incomplete)".into(),
            },
        )
    })
}

/// Number of bits of an integer whose values span `0..=span`: the smallest `b` with
/// `2^b > span`.
pub(crate) fn bit_count(span: u128) -> usize {
    let mut b = 0;
    while b < 127 && (1u128 << b) <= span {
        b += 1;
    }
    b
}

/// Slugs' compiler's bit names for `name: min...max`.
pub(crate) fn bit_names(name: &str, min: i64, max: i64) -> Vec<String> {
    let n = bit_count((max as i128 - min as i128) as u128);
    (0..n)
        .map(|i| {
            if i == 0 {
                format!("{name}@0.{min}.{max}")
            } else {
                format!("{name}@{i}")
            }
        })
        .collect()
}

/// A constant as a little-endian bit vector (no leading zeros; 0 is empty).
pub(crate) fn const_bits(mut v: u128) -> Vec<NodeId> {
    let mut out = Vec::new();
    while v != 0 {
        out.push(if v & 1 == 1 { TRUE } else { FALSE });
        v >>= 1;
    }
    out
}

/// Ripple-carry sum of two unsigned little-endian bit vectors (full width, no overflow).
pub(crate) fn add(arena: &mut FormulaArena, a: &[NodeId], b: &[NodeId]) -> Vec<NodeId> {
    let n = a.len().max(b.len());
    let mut out = Vec::with_capacity(n + 1);
    let mut carry = FALSE;
    for i in 0..n {
        let x = a.get(i).copied().unwrap_or(FALSE);
        let y = b.get(i).copied().unwrap_or(FALSE);
        let xy = arena.xor(x, y);
        out.push(arena.xor(xy, carry));
        let both = arena.and2(x, y);
        let prop = arena.and2(carry, xy);
        carry = arena.or2(both, prop);
    }
    if carry != FALSE {
        out.push(carry);
    }
    out
}

/// A comparison operator between integer expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cmp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// `a < b` (`or_equal == false`) or `a <= b` for unsigned bit vectors, LSB first.
fn less(arena: &mut FormulaArena, a: &[NodeId], b: &[NodeId], or_equal: bool) -> NodeId {
    let n = a.len().max(b.len());
    let mut acc = if or_equal { TRUE } else { FALSE };
    for i in 0..n {
        let x = a.get(i).copied().unwrap_or(FALSE);
        let y = b.get(i).copied().unwrap_or(FALSE);
        let nx = arena.not(x);
        let strict = arena.and2(nx, y);
        let same = arena.iff(x, y);
        let keep = arena.and2(same, acc);
        acc = arena.or2(strict, keep);
    }
    acc
}

/// The comparison `a op b` of unsigned bit vectors.
pub(crate) fn compare(arena: &mut FormulaArena, a: &[NodeId], b: &[NodeId], op: Cmp) -> NodeId {
    match op {
        Cmp::Eq | Cmp::Ne => {
            let n = a.len().max(b.len());
            let mut eqs = Vec::with_capacity(n);
            for i in 0..n {
                let x = a.get(i).copied().unwrap_or(FALSE);
                let y = b.get(i).copied().unwrap_or(FALSE);
                eqs.push(arena.iff(x, y));
            }
            let e = arena.and(eqs);
            if op == Cmp::Eq {
                e
            } else {
                arena.not(e)
            }
        }
        Cmp::Lt => less(arena, a, b, false),
        Cmp::Le => less(arena, a, b, true),
        Cmp::Gt => less(arena, b, a, false),
        Cmp::Ge => less(arena, b, a, true),
    }
}

/// The range constraint `bits <= span` (the compiler adds it when `span + 1` is not a
/// power of two), over the current or next copy.
pub(crate) fn range_limit(
    arena: &mut FormulaArena,
    bits: &[crate::logic::VarId],
    primed: bool,
    span: u128,
) -> NodeId {
    let vars: Vec<NodeId> = bits.iter().map(|&b| arena.var(b, primed)).collect();
    let c = const_bits(span);
    compare(arena, &vars, &c, Cmp::Le)
}

/// A spec with the given environment and system variables and no formulas yet, for both
/// readers; a name the vocabulary refuses as a duplicate is reported without a position.
pub(crate) fn empty_spec(
    file: &str,
    env: Vec<String>,
    sys: Vec<String>,
) -> Result<Spec, SpecError> {
    let vocab = crate::logic::Vocabulary::new(env, sys).map_err(|d| SpecError {
        file: file.to_string(),
        pos: None,
        kind: SpecErrorKind::DuplicateVariable(d),
    })?;
    Ok(Spec {
        vocab,
        ..Spec::default()
    })
}
