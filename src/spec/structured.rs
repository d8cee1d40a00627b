//! Reading `.structuredslugs`, with the semantics of Slugs' `compiler.py`.
//!
//! * Declarations: `name` (boolean) or `name: min...max` (integer, encoded as the bits
//!   `name@0.min.max`, `name@1`, ... holding `value - min`, least significant first; no bits
//!   when `min == max`). Range constraints are added when `max - min + 1` is not a power of
//!   two (as [`Origin::RangeLimit`] lines at the end of `*_INIT` and `*_TRANS`).
//! * A formula line that is a valid prefix formula over declared booleans and bits (or
//!   contains a `$` token) is read as prefix, as the compiler does; otherwise as infix.
//! * Infix, loosest first (all binary operators left-associative, as in `grammar.wi`):
//!   `<->` (`<-->`), `->` (`-->`), `^`, `|` (`||`, `\/`), `&` (`&&`, `/\`), then the
//!   unary `!` (`~`), `next` / `X` / `()`, then comparisons `= != < <= > >=` between sums
//!   of integer variables and numerals. `a -> b -> c` is `(a -> b) -> c`.
//! * Extensions over the compiler: `-` in sums (moved to the other side, so comparisons
//!   keep the mathematical meaning), `^`, negative bounds, bare `1`/`0` as constants,
//!   trailing `# comments`, `@` in boolean names (so `.slugsin` bit names can be written
//!   back).

use super::common::{
    add, bit_count, bit_names, check_tokens, check_use, compare, const_bits, empty_spec,
    parse_prefix, range_limit, scan, split_tokens, Cmp, Key, RawLine,
};
use super::{
    IntVar, Line, Origin, Pos, Section, Spec, SpecError, SpecErrorKind, MAX_FORMULA_NODES,
    MAX_LINE_TOKENS,
};
use crate::logic::{FormulaArena, NodeId, Player, VarId, FALSE, TRUE};
use hashbrown::HashMap;

/// The deepest nesting the infix parser accepts.
pub const MAX_DEPTH: usize = 2000;

/// The most integer terms one sum may have: each term becomes an adder over all bits of
/// the sum so far, so an unbounded sum (a 50 MB line of `x + x + ...`) would build
/// formulas far larger than the file.
pub const MAX_SUM_TERMS: usize = 4096;

const KEYWORDS: [&str; 9] = [
    "X",
    "F",
    "G",
    "U",
    "W",
    "FALSE",
    "TRUE",
    "next",
    "LEASTSIGNIFICANTBITOVERWRITES",
];

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || matches!(c, '_' | '.' | '\'' | '@')
}

fn is_ident_char(c: char) -> bool {
    is_ident_start(c) || c.is_ascii_digit()
}

/// Whether `name` can be written as an infix identifier (as the compiler tokenizes them),
/// i.e. whether a variable of this name can be declared in `.structuredslugs`.
pub fn is_infix_name(name: &str) -> bool {
    let mut cs = name.chars();
    cs.next().is_some_and(is_ident_start)
        && cs.all(is_ident_char)
        && !KEYWORDS.contains(&name)
        && !name.contains('\'')
}

fn check_name(name: &str, integer: bool) -> Result<(), String> {
    if name.is_empty() {
        return Err("the name is empty".into());
    }
    if name.contains('\'') {
        return Err("names cannot contain \"'\" (it marks the next-state copy)".into());
    }
    if integer && name.contains('@') {
        return Err("integer names cannot contain '@' (it names their bits)".into());
    }
    if KEYWORDS.contains(&name) {
        return Err("this is a keyword".into());
    }
    if !is_infix_name(name) {
        return Err(
            "names start with a letter, '_', '.' or '@' and continue with letters, digits, '_', '.' or '@'"
                .into(),
        );
    }
    Ok(())
}

#[derive(Clone, Copy)]
enum Sym {
    Bool(VarId),
    Int(usize),
}

struct Decl {
    name: String,
    pos: Pos,
    range: Option<(i64, i64)>,
}

fn parse_bound(s: &str) -> Option<i64> {
    let t = s.trim();
    let digits = t.strip_prefix(['-', '+']).unwrap_or(t);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    t.parse().ok()
}

fn parse_decl(l: &RawLine, file: &str) -> Result<Decl, SpecError> {
    let pos = Pos {
        line: l.line,
        col: l.col,
    };
    let Some(colon) = l.text.find(':') else {
        let name = l.text.clone();
        check_name(&name, false)
            .map_err(|w| SpecError::at(file, pos, SpecErrorKind::BadName(name.clone(), w)))?;
        return Ok(Decl {
            name,
            pos,
            range: None,
        });
    };
    let name = l.text[..colon].trim().to_string();
    check_name(&name, true)
        .map_err(|w| SpecError::at(file, pos, SpecErrorKind::BadName(name.clone(), w)))?;
    let rest = &l.text[colon + 1..];
    let rcol = l.col
        + l.text[..colon + 1].chars().count() as u32
        + (rest.chars().count() - rest.trim_start().chars().count()) as u32;
    let rpos = Pos {
        line: l.line,
        col: rcol,
    };
    let bad = |why: String| SpecError::at(file, rpos, SpecErrorKind::BadRange(name.clone(), why));
    let rest = rest.trim();
    if rest.is_empty() {
        return Err(bad("the range is empty; write name: min...max".into()));
    }
    let parts: Vec<&str> = rest.split("...").collect();
    if parts.len() != 2 {
        return Err(bad(format!(
            "'{rest}' is not of the form min...max with integer bounds"
        )));
    }
    let (Some(min), Some(max)) = (parse_bound(parts[0]), parse_bound(parts[1])) else {
        // Digits that do not fit get their own message: the form is right, the size not.
        let too_big = |p: &str| {
            let d = p.strip_prefix(['-', '+']).unwrap_or(p);
            !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()) && parse_bound(p).is_none()
        };
        if let Some(big) = parts.iter().map(|p| p.trim()).find(|p| too_big(p)) {
            return Err(bad(format!(
                "the bound {big} does not fit in a signed 64-bit integer"
            )));
        }
        return Err(bad(format!(
            "'{rest}' is not of the form min...max with integer bounds"
        )));
    };
    if min > max {
        return Err(bad(format!(
            "the minimum {min} is larger than the maximum {max}"
        )));
    }
    if (max as i128 - min as i128) >= (1i128 << 62) {
        return Err(bad("max - min must be below 2^62".into()));
    }
    Ok(Decl {
        name,
        pos,
        range: Some((min, max)),
    })
}

/// Stack for the parsing thread: enough for [`MAX_DEPTH`] nested levels of the recursive
/// descent parser (about fifteen frames per level).
const PARSE_STACK: usize = 256 << 20;

/// Parses `.structuredslugs` text; `file` names it in errors.
///
/// Runs on a helper thread with a large stack so that formulas nested up to
/// [`MAX_DEPTH`] levels parse on any caller's thread; deeper nesting is an error.
pub fn parse(text: &str, file: &str) -> Result<Spec, SpecError> {
    std::thread::scope(|sc| {
        match std::thread::Builder::new()
            .name("structuredslugs-parser".into())
            .stack_size(PARSE_STACK)
            .spawn_scoped(sc, || parse_here(text, file))
        {
            Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Err(_) => parse_here(text, file),
        }
    })
}

fn parse_here(text: &str, file: &str) -> Result<Spec, SpecError> {
    let sections = scan(text, file)?;
    // Declarations: all of [INPUT] first, then [OUTPUT], as the compiler processes them.
    let mut decls: [Vec<Decl>; 2] = [Vec::new(), Vec::new()];
    for (who, sec) in [(0, Section::Input), (1, Section::Output)] {
        for (key, lines) in &sections {
            if *key == Key::Std(sec) {
                for l in lines {
                    decls[who].push(parse_decl(l, file)?);
                }
            }
        }
    }
    let mut seen: HashMap<String, ()> = HashMap::new();
    let mut names: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    for who in 0..2 {
        for d in &decls[who] {
            let mut mine = vec![d.name.clone()];
            if let Some((min, max)) = d.range {
                mine.extend(bit_names(&d.name, min, max));
            }
            for n in &mine {
                if seen.insert(n.clone(), ()).is_some() {
                    return Err(SpecError::at(
                        file,
                        d.pos,
                        SpecErrorKind::DuplicateVariable(n.clone()),
                    ));
                }
            }
            match d.range {
                None => names[who].push(d.name.clone()),
                Some(_) => names[who].extend(mine.into_iter().skip(1)),
            }
        }
    }
    let [env, sys] = names;
    let mut spec = empty_spec(file, env, sys)?;
    let mut syms: HashMap<String, Sym> = HashMap::new();
    for (id, v) in spec.vocab.iter() {
        syms.insert(v.name.clone(), Sym::Bool(id));
    }
    for (who, player) in [(0, Player::Env), (1, Player::Sys)] {
        for d in &decls[who] {
            if let Some((min, max)) = d.range {
                let bits: Vec<VarId> = bit_names(&d.name, min, max)
                    .iter()
                    .map(|n| spec.vocab.get(n).expect("bit declared"))
                    .collect();
                syms.insert(d.name.clone(), Sym::Int(spec.ints.len()));
                spec.ints.push(IntVar {
                    name: d.name.clone(),
                    player,
                    min,
                    max,
                    bits,
                });
            }
        }
    }
    for (key, lines) in &sections {
        if matches!(key, Key::Std(Section::Input | Section::Output)) {
            continue;
        }
        let mut out = Vec::with_capacity(lines.len());
        for l in lines {
            let f = formula_line(&mut spec, &syms, key, l, file)?;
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
    // Range constraints, in declaration order, at the end of the sections.
    for i in 0..spec.ints.len() {
        let iv = spec.ints[i].clone();
        let span = (iv.max as i128 - iv.min as i128) as u128;
        if (1u128 << iv.bits.len()) == span + 1 {
            continue;
        }
        let (init, trans) = match iv.player {
            Player::Env => (Section::EnvInit, Section::EnvTrans),
            Player::Sys => (Section::SysInit, Section::SysTrans),
        };
        let cur = range_limit(&mut spec.arena, &iv.bits, false, span);
        let next = range_limit(&mut spec.arena, &iv.bits, true, span);
        spec.section_mut(init).push(Line {
            formula: cur,
            origin: Origin::RangeLimit(i),
        });
        spec.section_mut(trans).push(Line {
            formula: next,
            origin: Origin::RangeLimit(i),
        });
    }
    Ok(spec)
}

/// The compiler's test for "already a slugs formula": a `$` token, or a valid prefix
/// formula over `| & ^ !`, `1`, `0` and declared booleans (primed or not).
fn is_prefix_line(toks: &[super::common::Tok<'_>], syms: &HashMap<String, Sym>) -> bool {
    if toks.iter().any(|t| t.text == "$") {
        return true;
    }
    let mut stack = 0usize;
    for t in toks.iter().rev() {
        match t.text {
            "|" | "&" | "^" => {
                if stack < 2 {
                    return false;
                }
                stack -= 1;
            }
            "!" => {}
            "1" | "0" => stack += 1,
            name => {
                let base = name.strip_suffix('\'').unwrap_or(name);
                if matches!(syms.get(base), Some(Sym::Bool(_))) {
                    stack += 1;
                } else {
                    return false;
                }
            }
        }
    }
    stack == 1
}

fn formula_line(
    spec: &mut Spec,
    syms: &HashMap<String, Sym>,
    key: &Key,
    l: &RawLine,
    file: &str,
) -> Result<NodeId, SpecError> {
    check_tokens(l, file)?;
    let toks = split_tokens(&l.text, l.col);
    let end_col = l.col + l.text.chars().count() as u32;
    if is_prefix_line(&toks, syms) {
        let vocab = &spec.vocab;
        let mut resolve = |arena: &mut FormulaArena, name: &str| -> Result<NodeId, SpecErrorKind> {
            let (base, primed) = match name.strip_suffix('\'') {
                Some(b) => (b, true),
                None => (name, false),
            };
            match syms.get(base) {
                Some(Sym::Bool(v)) => {
                    check_use(base, vocab.player(*v), primed, key)?;
                    Ok(arena.var(*v, primed))
                }
                Some(Sym::Int(_)) => Err(SpecErrorKind::Unexpected {
                    found: format!("integer variable '{name}'"),
                    expected: "a boolean variable, operator or constant in a prefix formula".into(),
                }),
                None => Err(SpecErrorKind::UndeclaredVariable(name.to_string())),
            }
        };
        return parse_prefix(&toks, end_col, &mut spec.arena, &mut resolve, file, l.line);
    }
    // The whitespace tokens can take as much memory as the infix tokens (long lines).
    drop(toks);
    let tokens = lex(&l.text, l.col, file, l.line)?;
    let mut p = Infix {
        spec,
        syms,
        key,
        toks: tokens,
        i: 0,
        depth: 0,
        primed: false,
        file,
        line: l.line,
        end_col,
    };
    let (v, col) = p.iff()?;
    if p.i < p.toks.len() {
        let t = &p.toks[p.i];
        let expected = match t.tok {
            T::RParen | T::RBrack => "an operator or end of line (unbalanced bracket)",
            _ => "a binary operator or end of line",
        };
        return Err(p.err_at(
            t.col,
            SpecErrorKind::Unexpected {
                found: t.describe(),
                expected: expected.into(),
            },
        ));
    }
    p.boolean(v, col)
}

// ----------------------------------------------------------------------------------------
// Infix lexer

#[derive(Clone, Debug, PartialEq, Eq)]
enum T {
    Ident(String),
    Num(String),
    Op(&'static str),
    LParen,
    RParen,
    LBrack,
    RBrack,
}

#[derive(Clone, Debug)]
struct Token {
    tok: T,
    col: u32,
}

impl Token {
    fn describe(&self) -> String {
        match &self.tok {
            T::Ident(s) => format!("'{s}'"),
            T::Num(s) => format!("number {s}"),
            T::Op(o) => format!("'{o}'"),
            T::LParen => "'('".into(),
            T::RParen => "')'".into(),
            T::LBrack => "'['".into(),
            T::RBrack => "']'".into(),
        }
    }
}

const OPS: [&str; 24] = [
    "<-->", "-->", "<->", "->", "<=", ">=", "!=", "&&", "||", "/\\", "\\/", "<>", "!", "~", "&",
    "|", "^", "=", "<", ">", "+", "-", "*", "#",
];

fn lex(text: &str, col0: u32, file: &str, line: u32) -> Result<Vec<Token>, SpecError> {
    let cs: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        let col = col0 + i as u32;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if out.len() >= MAX_LINE_TOKENS {
            return Err(SpecError::at(
                file,
                Pos { line, col },
                SpecErrorKind::LineTooLong(MAX_LINE_TOKENS),
            ));
        }
        if is_ident_start(c) {
            let s = i;
            while i < cs.len() && is_ident_char(cs[i]) {
                i += 1;
            }
            out.push(Token {
                tok: T::Ident(cs[s..i].iter().collect()),
                col,
            });
            continue;
        }
        if c.is_ascii_digit() {
            let s = i;
            while i < cs.len() && cs[i].is_ascii_digit() {
                i += 1;
            }
            out.push(Token {
                tok: T::Num(cs[s..i].iter().collect()),
                col,
            });
            continue;
        }
        let simple = match c {
            '(' => Some(T::LParen),
            ')' => Some(T::RParen),
            '[' => Some(T::LBrack),
            ']' => Some(T::RBrack),
            _ => None,
        };
        if let Some(t) = simple {
            out.push(Token { tok: t, col });
            i += 1;
            continue;
        }
        let op = OPS.iter().find(|o| {
            let mut rest = cs[i..].iter();
            o.chars().all(|c| rest.next() == Some(&c))
        });
        match op {
            Some(o) => {
                out.push(Token { tok: T::Op(o), col });
                i += o.chars().count();
            }
            None => {
                return Err(SpecError::at(
                    file,
                    Pos { line, col },
                    SpecErrorKind::Unexpected {
                        found: format!("character {c:?}"),
                        expected: "a variable, number, operator or bracket".into(),
                    },
                ))
            }
        }
    }
    Ok(out)
}

// ----------------------------------------------------------------------------------------
// Infix parser

/// A linear integer expression: signed integer-variable terms and a constant.
#[derive(Clone, Debug, Default)]
struct Sum {
    /// (negated, int index, primed)
    terms: Vec<(bool, usize, bool)>,
    constant: i128,
}

#[derive(Clone, Debug)]
enum Val {
    Bool(NodeId),
    /// A bare numeral (may be used as the constant `1`/`0` in boolean position).
    Numeral(i128),
    Num(Sum),
}

struct Infix<'a> {
    spec: &'a mut Spec,
    syms: &'a HashMap<String, Sym>,
    key: &'a Key,
    toks: Vec<Token>,
    i: usize,
    depth: usize,
    primed: bool,
    file: &'a str,
    line: u32,
    end_col: u32,
}

type R<T> = Result<T, SpecError>;

impl Infix<'_> {
    fn err_at(&self, col: u32, kind: SpecErrorKind) -> SpecError {
        SpecError::at(
            self.file,
            Pos {
                line: self.line,
                col,
            },
            kind,
        )
    }

    fn peek(&self) -> Option<&T> {
        self.toks.get(self.i).map(|t| &t.tok)
    }

    fn peek_op(&self) -> Option<&'static str> {
        match self.peek() {
            Some(T::Op(o)) => Some(o),
            _ => None,
        }
    }

    fn col(&self) -> u32 {
        self.toks.get(self.i).map_or(self.end_col, |t| t.col)
    }

    fn unexpected(&self, expected: &str) -> SpecError {
        let found = self
            .toks
            .get(self.i)
            .map_or("end of line".to_string(), Token::describe);
        self.err_at(
            self.col(),
            SpecErrorKind::Unexpected {
                found,
                expected: expected.into(),
            },
        )
    }

    /// Called once per operand: bounds the nesting depth and the size of the arena.
    fn enter(&mut self) -> R<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err_at(self.col(), SpecErrorKind::TooDeep(MAX_DEPTH)));
        }
        self.check_size()
    }

    fn check_size(&self) -> R<()> {
        if self.spec.arena.len() > MAX_FORMULA_NODES {
            return Err(self.err_at(self.col(), SpecErrorKind::TooManyNodes(MAX_FORMULA_NODES)));
        }
        Ok(())
    }

    /// Coerces to a boolean formula.
    fn boolean(&self, v: Val, col: u32) -> R<NodeId> {
        match v {
            Val::Bool(b) => Ok(b),
            Val::Numeral(0) => Ok(FALSE),
            Val::Numeral(1) => Ok(TRUE),
            Val::Numeral(_) | Val::Num(_) => Err(self.err_at(
                col,
                SpecErrorKind::Unexpected {
                    found: "integer expression".into(),
                    expected: "a comparison (= != < <= > >=) to make it a formula".into(),
                },
            )),
        }
    }

    fn number(&self, v: Val, col: u32) -> R<Sum> {
        match v {
            Val::Num(s) => Ok(s),
            Val::Numeral(n) => Ok(Sum {
                terms: Vec::new(),
                constant: n,
            }),
            Val::Bool(_) => Err(self.err_at(
                col,
                SpecErrorKind::Unexpected {
                    found: "boolean formula".into(),
                    expected: "an integer expression".into(),
                },
            )),
        }
    }

    /// Left-associative binary level over `next`, with operators `ops`.
    fn binary(
        &mut self,
        ops: &[&str],
        next: fn(&mut Self) -> R<(Val, u32)>,
        build: fn(&mut FormulaArena, NodeId, NodeId) -> NodeId,
    ) -> R<(Val, u32)> {
        let (mut l, col) = next(self)?;
        while self.peek_op().is_some_and(|o| ops.contains(&o)) {
            let lb = self.boolean(l, col)?;
            self.i += 1;
            let rcol = self.col();
            let (r, _) = next(self)?;
            let rb = self.boolean(r, rcol)?;
            l = Val::Bool(build(&mut self.spec.arena, lb, rb));
        }
        Ok((l, col))
    }

    /// N-ary level (`&`, `|`): collects a chain into one node.
    fn nary(
        &mut self,
        ops: &[&str],
        next: fn(&mut Self) -> R<(Val, u32)>,
        and: bool,
    ) -> R<(Val, u32)> {
        let (first, col) = next(self)?;
        if !self.peek_op().is_some_and(|o| ops.contains(&o)) {
            return Ok((first, col));
        }
        let mut kids = vec![self.boolean(first, col)?];
        while self.peek_op().is_some_and(|o| ops.contains(&o)) {
            self.i += 1;
            let rcol = self.col();
            let (r, _) = next(self)?;
            kids.push(self.boolean(r, rcol)?);
        }
        let a = &mut self.spec.arena;
        Ok((Val::Bool(if and { a.and(kids) } else { a.or(kids) }), col))
    }

    fn iff(&mut self) -> R<(Val, u32)> {
        self.binary(&["<->", "<-->"], Self::implication, FormulaArena::iff)
    }

    fn implication(&mut self) -> R<(Val, u32)> {
        self.binary(&["->", "-->"], Self::xor, FormulaArena::implies)
    }

    fn xor(&mut self) -> R<(Val, u32)> {
        self.binary(&["^"], Self::disjunction, FormulaArena::xor)
    }

    fn disjunction(&mut self) -> R<(Val, u32)> {
        self.nary(&["|", "||", "\\/"], Self::conjunction, false)
    }

    fn conjunction(&mut self) -> R<(Val, u32)> {
        self.nary(&["&", "&&", "/\\"], Self::temporal, true)
    }

    fn temporal(&mut self) -> R<(Val, u32)> {
        let v = self.unary()?;
        if let Some(T::Ident(s)) = self.peek() {
            if s == "U" || s == "W" {
                let s = s.clone();
                return Err(self.err_at(self.col(), SpecErrorKind::TemporalOperator(s)));
            }
        }
        Ok(v)
    }

    fn unary(&mut self) -> R<(Val, u32)> {
        self.enter()?;
        let col = self.col();
        let r = match self.peek().cloned() {
            Some(T::Op("!" | "~")) => {
                self.i += 1;
                let ocol = self.col();
                let (v, _) = self.unary()?;
                let b = self.boolean(v, ocol)?;
                Ok((Val::Bool(self.spec.arena.not(b)), col))
            }
            Some(T::Op("<>")) => {
                Err(self.err_at(col, SpecErrorKind::TemporalOperator("<>".into())))
            }
            Some(T::LBrack)
                if matches!(self.toks.get(self.i + 1).map(|t| &t.tok), Some(T::RBrack)) =>
            {
                Err(self.err_at(col, SpecErrorKind::TemporalOperator("[]".into())))
            }
            Some(T::Ident(s)) if s == "F" || s == "G" || s == "U" || s == "W" => {
                Err(self.err_at(col, SpecErrorKind::TemporalOperator(s)))
            }
            Some(T::Ident(s)) if s == "next" || s == "X" => {
                self.i += 1;
                self.next_op(col, &s)
            }
            Some(T::LParen)
                if matches!(self.toks.get(self.i + 1).map(|t| &t.tok), Some(T::RParen)) =>
            {
                self.i += 2;
                self.next_op(col, "()")
            }
            _ => self.comparison(),
        };
        self.depth -= 1;
        r
    }

    fn next_op(&mut self, col: u32, name: &str) -> R<(Val, u32)> {
        if self.primed {
            return Err(self.err_at(
                col,
                SpecErrorKind::Unexpected {
                    found: format!("'{name}'"),
                    expected: "no nested next operator (the formula is already primed)".into(),
                },
            ));
        }
        if let Key::Std(s) = self.key {
            if !s.allows_primes() {
                return Err(self.err_at(
                    col,
                    SpecErrorKind::PrimeNotAllowed(format!("{name}(...)"), s.header().into()),
                ));
            }
        }
        self.primed = true;
        let r = self.unary();
        self.primed = false;
        let (v, vcol) = r?;
        let b = self.boolean(v, vcol)?;
        Ok((Val::Bool(b), col))
    }

    fn comparison(&mut self) -> R<(Val, u32)> {
        let (l, col) = self.sum()?;
        let op = match self.peek_op() {
            Some("=") => Cmp::Eq,
            Some("!=") => Cmp::Ne,
            Some("<") => Cmp::Lt,
            Some("<=") => Cmp::Le,
            Some(">") => Cmp::Gt,
            Some(">=") => Cmp::Ge,
            _ => return Ok((l, col)),
        };
        let ls = self.number(l, col)?;
        self.i += 1;
        let rcol = self.col();
        let (r, _) = self.sum()?;
        let rs = self.number(r, rcol)?;
        let v = self.build_comparison(ls, rs, op);
        self.check_size()?;
        Ok((Val::Bool(v), col))
    }

    fn sum(&mut self) -> R<(Val, u32)> {
        let (first, col) = self.term()?;
        if !matches!(self.peek_op(), Some("+" | "-")) {
            if self.peek_op() == Some("*") {
                return Err(self.err_at(
                    self.col(),
                    SpecErrorKind::Arithmetic(
                        "multiplication is not supported (Slugs' compiler does not support it either)"
                            .into(),
                    ),
                ));
            }
            return Ok((first, col));
        }
        let mut acc = self.number(first, col)?;
        while let Some(op @ ("+" | "-")) = self.peek_op() {
            self.i += 1;
            let tcol = self.col();
            let (t, _) = self.term()?;
            let s = self.number(t, tcol)?;
            let neg = op == "-";
            for (n, v, p) in s.terms {
                acc.terms.push((n ^ neg, v, p));
            }
            if acc.terms.len() > MAX_SUM_TERMS {
                return Err(self.err_at(
                    tcol,
                    SpecErrorKind::Arithmetic(format!(
                        "a sum of more than {MAX_SUM_TERMS} integer terms is not supported"
                    )),
                ));
            }
            acc.constant = if neg {
                acc.constant.checked_sub(s.constant)
            } else {
                acc.constant.checked_add(s.constant)
            }
            .ok_or_else(|| {
                self.err_at(tcol, SpecErrorKind::Arithmetic("constant too large".into()))
            })?;
        }
        if self.peek_op() == Some("*") {
            return Err(self.err_at(
                self.col(),
                SpecErrorKind::Arithmetic(
                    "multiplication is not supported (Slugs' compiler does not support it either)"
                        .into(),
                ),
            ));
        }
        Ok((Val::Num(acc), col))
    }

    fn term(&mut self) -> R<(Val, u32)> {
        let col = self.col();
        let Some(tok) = self.peek().cloned() else {
            return Err(self.unexpected("a variable, constant, number or '('"));
        };
        match tok {
            T::Num(s) => {
                self.i += 1;
                let n: i128 = s
                    .parse::<u64>()
                    .map_err(|_| {
                        self.err_at(
                            col,
                            SpecErrorKind::Arithmetic(format!(
                                "number {s} is too large (at most {})",
                                u64::MAX
                            )),
                        )
                    })?
                    .into();
                Ok((Val::Numeral(n), col))
            }
            T::LParen | T::LBrack => {
                self.i += 1;
                let (v, _) = self.iff()?;
                let close = if tok == T::LParen {
                    T::RParen
                } else {
                    T::RBrack
                };
                if self.peek() != Some(&close) {
                    return Err(self.unexpected(if close == T::RParen {
                        "')' or an operator"
                    } else {
                        "']' or an operator"
                    }));
                }
                self.i += 1;
                Ok((v, col))
            }
            T::Ident(s) => {
                match s.as_str() {
                    "TRUE" => {
                        self.i += 1;
                        return Ok((Val::Bool(TRUE), col));
                    }
                    "FALSE" => {
                        self.i += 1;
                        return Ok((Val::Bool(FALSE), col));
                    }
                    "LEASTSIGNIFICANTBITOVERWRITES" => {
                        return Err(self.err_at(
                            col,
                            SpecErrorKind::Arithmetic(
                                "LEASTSIGNIFICANTBITOVERWRITES is not supported".into(),
                            ),
                        ))
                    }
                    "F" | "G" | "U" | "W" => {
                        return Err(self.err_at(col, SpecErrorKind::TemporalOperator(s)))
                    }
                    "X" | "next" => {
                        return Err(self.unexpected("a variable, constant, number or '('"))
                    }
                    _ => {}
                }
                self.i += 1;
                let (base, primed) = match s.strip_suffix('\'') {
                    Some(b) => (b, true),
                    None => (s.as_str(), false),
                };
                if primed && self.primed {
                    return Err(self.err_at(
                        col,
                        SpecErrorKind::Unexpected {
                            found: format!("primed variable '{s}'"),
                            expected: "an unprimed variable inside next(...)".into(),
                        },
                    ));
                }
                let primed = primed || self.primed;
                let err = |k| self.err_at(col, k);
                match self.syms.get(base) {
                    Some(Sym::Bool(v)) => {
                        check_use(base, self.spec.vocab.player(*v), primed, self.key)
                            .map_err(err)?;
                        Ok((Val::Bool(self.spec.arena.var(*v, primed)), col))
                    }
                    Some(Sym::Int(k)) => {
                        check_use(base, self.spec.ints[*k].player, primed, self.key)
                            .map_err(err)?;
                        Ok((
                            Val::Num(Sum {
                                terms: vec![(false, *k, primed)],
                                constant: 0,
                            }),
                            col,
                        ))
                    }
                    None => Err(err(SpecErrorKind::UndeclaredVariable(s.clone()))),
                }
            }
            _ => Err(self.unexpected("a variable, constant, number or '('")),
        }
    }

    /// `l op r` with the mathematical meaning: every variable term stands for its bits
    /// plus its minimum; subtracted terms move to the other side.
    fn build_comparison(&mut self, l: Sum, r: Sum, op: Cmp) -> NodeId {
        let mut left: Vec<(usize, bool)> = Vec::new();
        let mut right: Vec<(usize, bool)> = Vec::new();
        // constant of (right - left)
        let mut c: i128 = r.constant - l.constant;
        for (side_left, s) in [(true, &l), (false, &r)] {
            for &(neg, k, p) in &s.terms {
                let min = self.spec.ints[k].min as i128;
                // a term on the left with + moves its min to the right as -min
                let on_left = side_left != neg;
                if on_left {
                    left.push((k, p));
                    c -= min;
                } else {
                    right.push((k, p));
                    c += min;
                }
            }
        }
        let arena = &mut self.spec.arena;
        let vec_of = |arena: &mut FormulaArena, terms: &[(usize, bool)], extra: u128| {
            let mut acc = const_bits(extra);
            // The largest value the sum can take on any valuation of the bits.
            let mut hi = extra;
            for &(k, p) in terms {
                let bits: Vec<NodeId> = self.spec.ints[k]
                    .bits
                    .clone()
                    .into_iter()
                    .map(|b| arena.var(b, p))
                    .collect();
                hi = hi.saturating_add((1u128 << bits.len()) - 1);
                acc = add(arena, &acc, &bits);
                // Bits above `hi`'s width are false on every valuation; the adder cannot
                // see that and would widen the sum by one bit per term (quadratic size).
                acc.truncate(bit_count(hi));
            }
            acc
        };
        let (lc, rc) = if c >= 0 {
            (0u128, c as u128)
        } else {
            ((-c) as u128, 0u128)
        };
        let a = vec_of(arena, &left, lc);
        let b = vec_of(arena, &right, rc);
        compare(arena, &a, &b, op)
    }
}

/// Number of bits of `x: min...max` (0 when `min == max`).
pub fn int_bits(min: i64, max: i64) -> usize {
    bit_count((max as i128 - min as i128).max(0) as u128)
}
