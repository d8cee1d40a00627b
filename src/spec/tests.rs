//! Unit tests of the spec readers and writers.

use super::*;
use crate::logic::{set_bit, Program};
use proptest::prelude::*;

fn parse_s(text: &str) -> Result<Spec, SpecError> {
    structured::parse(text, "t.structuredslugs")
}

/// Sets integer `iv` to `value` in `words`.
fn set_int(words: &mut [u64], iv: &IntVar, value: i64) {
    let v = (value - iv.min) as u64;
    for (i, b) in iv.bits.iter().enumerate() {
        set_bit(words, b.index(), (v >> i) & 1 == 1);
    }
}

/// Checks `formula` (over `x: 3...10` input, `y: 0...5` output, `z: -4...-4` output)
/// against `truth` on all values of x, y, x', y'.
fn check_int_semantics(formula: &str, truth: impl Fn(i64, i64, i64, i64) -> bool) {
    let text =
        format!("[INPUT]\nx: 3...10\n[OUTPUT]\ny: 0...5\nz: -4...-4\n[SYS_TRANS]\n{formula}\n");
    let spec = parse_s(&text).unwrap_or_else(|e| panic!("{e}"));
    let f = spec.sys_trans[0].formula;
    let prog = Program::compile(&spec.arena, f);
    let mut scratch = Vec::new();
    let (x, y) = (&spec.ints[0], &spec.ints[1]);
    for xv in 3..=10 {
        for yv in 0..=5 {
            for xn in 3..=10 {
                for yn in 0..=5 {
                    let mut cur = vec![0u64; spec.vocab.words()];
                    let mut next = cur.clone();
                    set_int(&mut cur, x, xv);
                    set_int(&mut cur, y, yv);
                    set_int(&mut next, x, xn);
                    set_int(&mut next, y, yn);
                    assert_eq!(
                        prog.eval(&cur, &next, &mut scratch),
                        truth(xv, yv, xn, yn),
                        "{formula} at x={xv} y={yv} x'={xn} y'={yn}"
                    );
                }
            }
        }
    }
}

#[test]
fn spec_int_semantics() {
    check_int_semantics("x + 2 <= y'", |x, _, _, yn| x + 2 <= yn);
    check_int_semantics("x = 9", |x, _, _, _| x == 9);
    check_int_semantics("x = 11", |_, _, _, _| false);
    check_int_semantics("x' != y + 3", |_, y, xn, _| xn != y + 3);
    check_int_semantics("x - y' > 1", |x, _, _, yn| x - yn > 1);
    check_int_semantics("y' + 3 >= x + 1", |x, _, _, yn| yn + 3 > x);
    check_int_semantics("x + y < x' - 2 + y'", |x, y, xn, yn| x + y < xn - 2 + yn);
    check_int_semantics("next(x + y = 12)", |_, _, xn, yn| xn + yn == 12);
    check_int_semantics("x + z = y", |x, y, _, _| x - 4 == y);
    check_int_semantics("(x + 1) = 4 & !(y = 2)", |x, y, _, _| x == 3 && y != 2);
    check_int_semantics("x >= 0", |_, _, _, _| true);
}

#[test]
fn spec_int_encoding_names_and_limits() {
    let s = parse_s("[INPUT]\nx: 3...10\nc: 2...2\n[OUTPUT]\ny: 0...5\nw: 0...3\n").unwrap();
    let names: Vec<&str> = s.vocab.iter().map(|(_, v)| v.name.as_str()).collect();
    assert_eq!(
        names,
        ["x@0.3.10", "x@1", "x@2", "y@0.0.5", "y@1", "y@2", "w@0.0.3", "w@1"]
    );
    assert_eq!(s.vocab.n_env(), 3);
    assert_eq!(s.ints.len(), 4);
    assert!(s.ints[1].bits.is_empty());
    // x spans 8 values (no limit), y spans 6 (limit), w spans 4 (no limit)
    assert!(s.env_init.is_empty() && s.env_trans.is_empty());
    assert_eq!(s.sys_init.len(), 1);
    assert_eq!(s.sys_init[0].origin, Origin::RangeLimit(2));
    assert_eq!(s.sys_trans[0].origin, Origin::RangeLimit(2));
    assert!(s.arena.support(s.sys_trans[0].formula).iter().all(|v| v.1));
}

#[test]
fn spec_infix_precedence() {
    let a = parse_s("[INPUT]\na\nb\nc\n[ENV_TRANS]\na -> b -> c\n(a -> b) -> c\na | b & c\na | (b & c)\n!a & b <-> c\n((!a) & b) <-> c\n").unwrap();
    let f = a.formulas(Section::EnvTrans);
    assert_eq!(f[0], f[1]);
    assert_eq!(f[2], f[3]);
    assert_eq!(f[4], f[5]);
}

#[test]
fn spec_prefix_lines_and_memo() {
    let s = parse_s("[INPUT]\na\nb\n[ENV_TRANS]\n& a b'\n$ 3 | a b & ? 0 a ! ? 1\n").unwrap();
    let t = slugsin::parse(
        "[INPUT]\na\nb\n[ENV_TRANS]\n& a b'\n$ 3 | a b & ? 0 a ! ? 1\n",
        "t",
    )
    .unwrap();
    assert!(spec_equal(&s, &t));
    let ar = &s.arena;
    let f = s.env_trans[1].formula;
    assert!(matches!(ar.node(f), crate::logic::Node::Not(_)));
}

fn err_s(text: &str) -> String {
    parse_s(text).unwrap_err().to_string()
}

fn err_p(text: &str) -> String {
    slugsin::parse(text, "t.slugsin").unwrap_err().to_string()
}

#[test]
fn spec_error_messages() {
    let f = "t.structuredslugs";
    assert_eq!(
        err_s("[INPUT]\na\n[SYS_TRANS]\na & bb\n"),
        format!("{f}:4:5: undeclared variable 'bb'")
    );
    assert_eq!(
        err_s("[INPUT]\na\n[SYS_INIT]\n!a'\n"),
        format!("{f}:4:2: primed variable 'a'' is not allowed in [SYS_INIT]")
    );
    assert_eq!(
        err_s("[INPUT]\na\n[OUTPUT]\n  a\n"),
        format!("{f}:4:3: variable 'a' is declared twice")
    );
    assert_eq!(
        err_s("[INPUT]\nx: 5...3\n"),
        format!("{f}:2:4: bad integer range for 'x': the minimum 5 is larger than the maximum 3")
    );
    assert_eq!(
        err_s("[INPUT]\nx:\n"),
        format!("{f}:2:3: bad integer range for 'x': the range is empty; write name: min...max")
    );
    assert_eq!(
        err_s("[INPUT]\nx: 1..3\n"),
        format!("{f}:2:4: bad integer range for 'x': '1..3' is not of the form min...max with integer bounds")
    );
    assert_eq!(
        err_s("[INPUT]\nx: 0...4611686018427387904\n"),
        format!("{f}:2:4: bad integer range for 'x': max - min must be below 2^62")
    );
    assert!(err_s("[INPUT]\n[FOO]\n")
        .starts_with(&format!("{f}:2:1: unknown section [FOO]; expected one of")));
    assert_eq!(
        err_s("a\n[INPUT]\n"),
        format!("{f}:1:1: expected a section header such as [INPUT] before 'a'")
    );
    assert_eq!(
        err_s("[INPUT]\na\n[SYS_TRANS]\na & & a\n"),
        format!("{f}:4:5: unexpected '&'; expected a variable, constant, number or '('")
    );
    assert_eq!(
        err_s("[INPUT]\na\n[SYS_TRANS]\n(a | a\n"),
        format!("{f}:4:7: unexpected end of line; expected ')' or an operator")
    );
    assert_eq!(
        err_s("[INPUT]\na\n[SYS_LIVENESS]\nG F a\n"),
        format!("{f}:4:1: temporal operator 'G' is not supported: only GR(1) sections are supported (write safety in [ENV_TRANS]/[SYS_TRANS] and liveness in [ENV_LIVENESS]/[SYS_LIVENESS])")
    );
    let deep = format!(
        "[INPUT]\na\n[SYS_TRANS]\n{}a{}\n",
        "(".repeat(5000),
        ")".repeat(5000)
    );
    assert_eq!(
        err_s(&deep),
        format!("{f}:4:2001: formula nested deeper than 2000 levels")
    );
    let deep = format!("[INPUT]\na\n[SYS_TRANS]\n{}a\n", "!".repeat(100_000));
    assert!(err_s(&deep).contains("nested deeper than 2000"));
    assert_eq!(
        err_s("[INPUT]\na b\n"),
        format!("{f}:2:1: invalid variable name 'a b': names start with a letter, '_', '.' or '@' and continue with letters, digits, '_', '.' or '@'")
    );
    assert_eq!(
        err_s("[INPUT]\nx: 0...3\n[SYS_TRANS]\nx * 2 = 1\n"),
        format!(
            "{f}:4:3: multiplication is not supported (Slugs' compiler does not support it either)"
        )
    );
    assert_eq!(
        err_s("[INPUT]\na\n[OUTPUT]\nb\n[ENV_INIT]\na & b\n"),
        format!("{f}:6:5: output variable 'b' is not allowed in [ENV_INIT]")
    );
    assert_eq!(
        err_s("[INPUT]\nx: 0...3\n[SYS_TRANS]\nx & x = 1\n"),
        format!("{f}:4:1: unexpected integer expression; expected a comparison (= != < <= > >=) to make it a formula")
    );
    let g = "t.slugsin";
    assert_eq!(
        err_p("[INPUT]\na\n[SYS_TRANS]\n$ 2 a ? 1\n"),
        format!("{g}:4:7: memo reference ?1 refers to no earlier '$' entry")
    );
    assert_eq!(
        err_p("[INPUT]\na\n[SYS_TRANS]\n& a\n"),
        format!("{g}:4:4: unexpected end of line; expected an operand (the prefix formula is incomplete)")
    );
    assert_eq!(
        err_p("[INPUT]\na\n[SYS_TRANS]\na a\n"),
        format!("{g}:4:3: unexpected 'a'; expected end of line (the formula is already complete)")
    );
    assert_eq!(
        err_p("[INPUT]\na\n[SYS_TRANS]\n| a c'\n"),
        format!("{g}:4:5: undeclared variable 'c''")
    );
    assert_eq!(
        err_p("[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\n| a b'\n"),
        format!("{g}:6:5: primed output variable 'b'' is not allowed in [ENV_TRANS]")
    );
    assert_eq!(
        err_p("[INPUT]\na\n[SYS_TRANS]\n$ x a\n"),
        format!("{g}:4:3: unexpected 'x'; expected a number after '$'")
    );
}

#[test]
fn spec_comments_and_late_declarations() {
    let s =
        parse_s("# head\n[SYS_TRANS]\nx' = x + 1 # count\n[SYS_TRANS]\nb\n[OUTPUT]\nx: 0...7\nb\n")
            .unwrap();
    assert_eq!(s.sys_trans.len(), 2);
    assert_eq!(s.ints[0].bits.len(), 3);
}

fn leaf(init: bool) -> BoxedStrategy<String> {
    let mut v: Vec<&'static str> = vec![
        "a",
        "b",
        "c",
        "TRUE",
        "FALSE",
        "i = 3",
        "j < i + 1",
        "i + j >= 2",
        "j + 1 = 2 - 1",
        "j != 0",
    ];
    if !init {
        v.extend(["a'", "c'", "i' = i + 1", "j' - 1 <= i", "next(c & !b)"]);
    }
    let v: Vec<String> = v.into_iter().map(String::from).collect();
    proptest::sample::select(v).boxed()
}

fn formula(init: bool) -> impl Strategy<Value = String> {
    leaf(init).prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| format!("!({a})")),
            (inner.clone(), inner.clone(), 0..5usize).prop_map(|(a, b, k)| {
                let op = ["&", "|", "->", "<->", "^"][k];
                format!("({a}) {op} ({b})")
            }),
            (inner.clone(), inner.clone(), inner).prop_map(|(a, b, c)| format!("{a} & {b} | {c}")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn spec_round_trip_random(init in proptest::collection::vec(formula(true), 0..3),
                         trans in proptest::collection::vec(formula(false), 0..3),
                         live in proptest::collection::vec(formula(false), 0..2)) {
        let mut text = String::from("[INPUT]\na\nb\ni: 1...5\n[OUTPUT]\nc\nj: -2...3\n[SYS_INIT]\n");
        for f in &init { text += f; text.push('\n'); }
        text += "[SYS_TRANS_HARD]\n";
        for f in &trans { text += f; text.push('\n'); }
        text += "[SYS_LIVENESS]\n";
        for f in &live { text += f; text.push('\n'); }
        let s = parse_s(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let w = write::to_structuredslugs(&s);
        let back = parse_s(&w).unwrap_or_else(|e| panic!("{e}\n{w}"));
        prop_assert!(spec_equal(&s, &back), "{}", w);
        let w = write::to_slugsin(&s);
        let back = slugsin::parse(&w, "t").unwrap_or_else(|e| panic!("{e}\n{w}"));
        prop_assert!(spec_equal(&s.to_plain(), &back), "{}", w);
    }
}

#[test]
fn long_sums_stay_linear() {
    // Found by fuzzing: the adder chain widened by one bit per term, so a sum of a few
    // thousand terms needed tens of millions of nodes. Widths now follow the sum's bound.
    let terms = vec!["x"; 4000].join(" + ");
    let text = format!("[INPUT]\nx: 0...5\n[OUTPUT]\ny: 0...3\n[SYS_TRANS]\ny' = {terms}\n");
    let spec = parse_s(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(spec.arena.len() < 500_000, "{} nodes", spec.arena.len());
    // And the meaning is unchanged on a short one (all values, out-of-range bits too).
    check_int_semantics("x + x + x + y = y' + 20", |x, y, _, yn| {
        3 * x + y == yn + 20
    });
}
