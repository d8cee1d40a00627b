//! Writing specs as `.slugsin` (for Slugs) and `.structuredslugs` (for people and for
//! Slugs' compiler).

use super::structured::is_infix_name;
use super::{Line, Origin, Section, Spec};
use crate::logic::{FormulaArena, Node, NodeId, Player, VarId, Vocabulary};
use hashbrown::HashMap;
use std::fmt::Write as _;

/// Formulas whose fully unshared size is at most this are printed infix.
pub const INFIX_MAX_TREE_SIZE: u64 = 5000;

/// Formulas nested deeper than this are printed prefix (the infix reader has a depth bound).
const INFIX_MAX_DEPTH: usize = 500;

/// Writes one formula in Slugs' prefix syntax. Nodes used more than once (other than
/// variables and their negations) are written once, in a `$ N ...` block, and referred to
/// with `? k`, so the text stays linear in the size of the DAG. `->` is written `| ! a b`,
/// `<->` as `! ^ a b`, n-ary `&`/`|` as left-nested binary operators.
pub fn prefix_formula(arena: &FormulaArena, vocab: &Vocabulary, root: NodeId) -> String {
    let nodes = arena.reachable(root);
    let mut parents: HashMap<NodeId, u32> = HashMap::new();
    for &n in &nodes {
        for c in arena.children(n) {
            *parents.entry(c).or_insert(0) += 1;
        }
    }
    let trivial = |n: NodeId| match arena.node(n) {
        Node::Const(_) | Node::Var { .. } => true,
        Node::Not(a) => matches!(arena.node(*a), Node::Var { .. }),
        _ => false,
    };
    let mut entries: Vec<NodeId> = nodes
        .iter()
        .copied()
        .filter(|&n| n != root && parents.get(&n).copied().unwrap_or(0) >= 2 && !trivial(n))
        .collect();
    let mut out = String::new();
    let slots: HashMap<NodeId, usize> = entries.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    if entries.is_empty() {
        write_tree(arena, vocab, root, &slots, &mut out);
        return out;
    }
    entries.push(root);
    let _ = write!(out, "$ {}", entries.len());
    for &e in &entries {
        out.push(' ');
        write_tree(arena, vocab, e, &slots, &mut out);
    }
    out
}

enum W<'a> {
    Node(NodeId),
    Tok(&'a str),
}

fn write_tree(
    arena: &FormulaArena,
    vocab: &Vocabulary,
    top: NodeId,
    slots: &HashMap<NodeId, usize>,
    out: &mut String,
) {
    let mut stack = vec![W::Node(top)];
    let mut first = true;
    while let Some(w) = stack.pop() {
        if !first {
            out.push(' ');
        }
        first = false;
        let n = match w {
            W::Tok(t) => {
                out.push_str(t);
                continue;
            }
            W::Node(n) => n,
        };
        if n != top {
            if let Some(k) = slots.get(&n) {
                let _ = write!(out, "? {k}");
                continue;
            }
        }
        match arena.node(n) {
            Node::Const(b) => out.push(if *b { '1' } else { '0' }),
            Node::Var { var, primed } => push_var(out, vocab, *var, *primed),
            Node::Not(a) => {
                out.push('!');
                stack.push(W::Node(*a));
            }
            Node::And(cs) | Node::Or(cs) => {
                let op = if matches!(arena.node(n), Node::And(_)) {
                    "&"
                } else {
                    "|"
                };
                for &c in cs.iter().rev() {
                    stack.push(W::Node(c));
                }
                for _ in 2..cs.len() {
                    stack.push(W::Tok(op));
                }
                out.push_str(op);
            }
            Node::Xor(a, b) => {
                out.push('^');
                stack.push(W::Node(*b));
                stack.push(W::Node(*a));
            }
            Node::Iff(a, b) => {
                out.push_str("! ^");
                stack.push(W::Node(*b));
                stack.push(W::Node(*a));
            }
            Node::Implies(a, b) => {
                out.push_str("| !");
                stack.push(W::Node(*b));
                stack.push(W::Node(*a));
            }
        }
    }
}

fn level(arena: &FormulaArena, n: NodeId) -> u8 {
    match arena.node(n) {
        Node::Iff(..) => 1,
        Node::Implies(..) => 2,
        // printed as `!(a <-> b)`, since Slugs' compiler has no `^`
        Node::Xor(..) => 6,
        Node::Or(_) => 4,
        Node::And(_) => 5,
        Node::Not(_) => 6,
        Node::Const(_) | Node::Var { .. } => 7,
    }
}

fn infix_rec(arena: &FormulaArena, vocab: &Vocabulary, n: NodeId, out: &mut String) {
    let child = |c: NodeId, paren: bool, out: &mut String| {
        if paren {
            out.push('(');
        }
        infix_rec(arena, vocab, c, out);
        if paren {
            out.push(')');
        }
    };
    match arena.node(n) {
        Node::Const(b) => out.push_str(if *b { "TRUE" } else { "FALSE" }),
        Node::Var { var, primed } => push_var(out, vocab, *var, *primed),
        Node::Not(a) => {
            out.push('!');
            child(*a, level(arena, *a) < 6, out);
        }
        Node::And(cs) | Node::Or(cs) => {
            let (op, lv) = if matches!(arena.node(n), Node::And(_)) {
                (" & ", 5)
            } else {
                (" | ", 4)
            };
            for (i, &c) in cs.iter().enumerate() {
                if i > 0 {
                    out.push_str(op);
                }
                child(c, level(arena, c) <= lv, out);
            }
        }
        Node::Xor(a, b) => {
            out.push_str("!(");
            infix_rec(arena, vocab, *a, out);
            out.push_str(" <-> ");
            child(*b, level(arena, *b) <= 1, out);
            out.push(')');
        }
        Node::Iff(a, b) | Node::Implies(a, b) => {
            let (op, lv) = match arena.node(n) {
                Node::Implies(..) => (" -> ", 2),
                _ => (" <-> ", 1),
            };
            child(*a, level(arena, *a) < lv, out);
            out.push_str(op);
            child(*b, level(arena, *b) <= lv, out);
        }
    }
}

/// Writes one formula infix with minimal parentheses (all binary operators read
/// left-associatively, as in Slugs' grammar); `a ^ b` is written `!(a <-> b)` since
/// Slugs' compiler does not translate `^`. Recursive: use on small formulas only.
pub fn infix_formula(arena: &FormulaArena, vocab: &Vocabulary, root: NodeId) -> String {
    let mut out = String::new();
    infix_rec(arena, vocab, root, &mut out);
    out
}

/// Whether a formula is small, shallow and over infix-friendly names, so it can be
/// printed infix and read back.
fn infix_ok(arena: &FormulaArena, vocab: &Vocabulary, root: NodeId) -> bool {
    if arena.tree_size(root) > INFIX_MAX_TREE_SIZE {
        return false;
    }
    let mut depth: HashMap<NodeId, usize> = HashMap::new();
    for n in arena.reachable(root) {
        if let Node::Var { var, primed } = arena.node(n) {
            let name = vocab.name(*var);
            // Slugs' compiler knows integer bits only unprimed.
            if !is_infix_name(name) || (*primed && name.contains('@')) {
                return false;
            }
        }
        let d = 1 + arena
            .children(n)
            .iter()
            .map(|c| depth[c])
            .max()
            .unwrap_or(0);
        depth.insert(n, d);
    }
    depth[&root] <= INFIX_MAX_DEPTH
}

fn write_lines(
    out: &mut String,
    header: &str,
    lines: &[Line],
    always: bool,
    f: &dyn Fn(NodeId) -> String,
) {
    let lines: Vec<&Line> = lines
        .iter()
        .filter(|l| !matches!(l.origin, Origin::RangeLimit(_)))
        .collect();
    if lines.is_empty() && !always {
        return;
    }
    out.push_str(header);
    out.push('\n');
    for l in lines {
        out.push_str(&f(l.formula));
        out.push('\n');
    }
    out.push('\n');
}

/// Writes a spec in Slugs' `.slugsin` format: integer bits declared as plain booleans,
/// `_HARD` sections merged into `[ENV_TRANS]`/`[SYS_TRANS]` (Slugs rejects them), range
/// lines kept, extra (repair) sections left out, formulas in prefix with `$` memo blocks.
pub fn to_slugsin(spec: &Spec) -> String {
    let mut out = String::new();
    for (h, p) in [("[INPUT]", Player::Env), ("[OUTPUT]", Player::Sys)] {
        out.push_str(h);
        out.push('\n');
        for (_, v) in spec.vocab.iter().filter(|(_, v)| v.player == p) {
            out.push_str(&v.name);
            out.push('\n');
        }
        out.push('\n');
    }
    let pf = |n: NodeId| prefix_formula(&spec.arena, &spec.vocab, n);
    let keep_all = |ls: &[Line]| -> Vec<Line> {
        ls.iter()
            .map(|l| Line {
                formula: l.formula,
                origin: Origin::Generated,
            })
            .collect()
    };
    let mut env_trans = keep_all(&spec.env_trans);
    env_trans.extend(keep_all(&spec.env_trans_hard));
    let mut sys_trans = keep_all(&spec.sys_trans);
    sys_trans.extend(keep_all(&spec.sys_trans_hard));
    let sections: [(&str, Vec<Line>); 6] = [
        ("[ENV_INIT]", keep_all(&spec.env_init)),
        ("[SYS_INIT]", keep_all(&spec.sys_init)),
        ("[ENV_TRANS]", env_trans),
        ("[SYS_TRANS]", sys_trans),
        ("[ENV_LIVENESS]", keep_all(&spec.env_liveness)),
        ("[SYS_LIVENESS]", keep_all(&spec.sys_liveness)),
    ];
    for (h, ls) in &sections {
        write_lines(&mut out, h, ls, false, &pf);
    }
    out
}

/// Writes a spec as `.structuredslugs`: integers declared `name: min...max` (their bits not
/// declared), range lines left out (the declarations imply them), `_HARD` and extra
/// sections kept; each formula infix when small (tree size at most
/// [`INFIX_MAX_TREE_SIZE`]), else as a prefix `$` line, which this crate's reader and Slugs'
/// compiler both accept.
pub fn to_structuredslugs(spec: &Spec) -> String {
    let mut out = String::new();
    let mut bit_of: HashMap<u32, usize> = HashMap::new();
    for (k, iv) in spec.ints.iter().enumerate() {
        for b in &iv.bits {
            bit_of.insert(b.0, k);
        }
    }
    for (h, p) in [("[INPUT]", Player::Env), ("[OUTPUT]", Player::Sys)] {
        out.push_str(h);
        out.push('\n');
        let mine: Vec<usize> = (0..spec.ints.len())
            .filter(|&k| spec.ints[k].player == p)
            .collect();
        let mut emitted = vec![false; spec.ints.len()];
        let decl = |k: usize, out: &mut String, emitted: &mut Vec<bool>| {
            for &j in &mine {
                if j < k && !emitted[j] && spec.ints[j].bits.is_empty() {
                    emitted[j] = true;
                    let iv = &spec.ints[j];
                    let _ = writeln!(out, "{}: {}...{}", iv.name, iv.min, iv.max);
                }
            }
            if !emitted[k] {
                emitted[k] = true;
                let iv = &spec.ints[k];
                let _ = writeln!(out, "{}: {}...{}", iv.name, iv.min, iv.max);
            }
        };
        for (id, v) in spec.vocab.iter().filter(|(_, v)| v.player == p) {
            match bit_of.get(&id.0) {
                Some(&k) => decl(k, &mut out, &mut emitted),
                None => {
                    out.push_str(&v.name);
                    out.push('\n');
                }
            }
        }
        for &j in &mine {
            if !emitted[j] {
                decl(j, &mut out, &mut emitted);
            }
        }
        out.push('\n');
    }
    let f = |n: NodeId| {
        if infix_ok(&spec.arena, &spec.vocab, n) {
            infix_formula(&spec.arena, &spec.vocab, n)
        } else {
            prefix_formula(&spec.arena, &spec.vocab, n)
        }
    };
    for s in Section::FORMULAS {
        write_lines(&mut out, s.header(), spec.section(s), false, &f);
    }
    for x in &spec.extra {
        write_lines(&mut out, &x.header, &x.lines, true, &f);
    }
    out
}

/// Writes a variable's name, with a prime for its next-state copy (both formats).
fn push_var(out: &mut String, vocab: &Vocabulary, var: VarId, primed: bool) {
    out.push_str(vocab.name(var));
    if primed {
        out.push('\'');
    }
}
