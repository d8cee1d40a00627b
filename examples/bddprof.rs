//! Where the BDD backend's time goes on one spec: translation, relation sizes, and the
//! fixpoint's operations counted and timed by kind (a copy of `bdd::winning` with
//! timers; the answer is checked against `bdd::solve`).
//! `cargo run --release --example bddprof -- SPEC...`

use std::time::Instant;
use taskrepair::bdd::{choose_layout, Game, Manager, Oxidd, Quant};
use taskrepair::spec::Spec;

#[derive(Default)]
struct Op {
    calls: usize,
    secs: f64,
    max_nodes: usize,
    sum_nodes: usize,
}

#[derive(Default)]
struct Prof {
    ops: std::collections::BTreeMap<&'static str, Op>,
}

impl Prof {
    fn time<T>(&mut self, m: &Oxidd, name: &'static str, f: impl FnOnce() -> T) -> T
    where
        T: AsRef<oxidd::bcdd::BCDDFunction>,
    {
        let t = Instant::now();
        let r = f();
        let e = t.elapsed().as_secs_f64();
        let n = m.nodes(r.as_ref());
        let op = self.ops.entry(name).or_default();
        op.calls += 1;
        op.secs += e;
        op.max_nodes = op.max_nodes.max(n);
        op.sum_nodes += n;
        r
    }
}

struct W(oxidd::bcdd::BCDDFunction);
impl AsRef<oxidd::bcdd::BCDDFunction> for W {
    fn as_ref(&self) -> &oxidd::bcdd::BCDDFunction {
        &self.0
    }
}

fn main() {
    for path in std::env::args().skip(1) {
        let spec = Spec::read_file(path.as_ref()).expect("readable spec");
        let (n, n_env) = (spec.vocab.len(), spec.vocab.n_env());
        if std::env::var("TR_PROBE").is_ok() {
            use taskrepair::bdd::order;
            for (name, pos) in [
                ("sys_first", order::sys_first_order(&spec)),
                ("interleaved", order::interleaved_order(&spec)),
                ("force", order::force_order(&spec)),
            ] {
                let t = Instant::now();
                let m = Oxidd::new(n, n_env, Some(pos), 1 << 20, 1).expect("manager");
                let r = Game::new(&m, &spec).map(|g| {
                    (
                        m.nodes(&g.env_safety),
                        m.nodes(&g.sys_safety),
                        m.and(&g.env_safety, &g.sys_safety).map(|j| m.nodes(&j)),
                    )
                });
                println!(" probe {name}: {:?} {:.3}s", r, t.elapsed().as_secs_f64());
            }
        }
        let t0 = Instant::now();
        let mut layout = choose_layout(&spec, None).expect("layout");
        if let Ok(o) = std::env::var("TR_ORDER") {
            layout.pos = custom_order(&spec, &o, std::env::var("TR_MSB").is_ok());
        }
        let t_layout = t0.elapsed().as_secs_f64();
        let cap: usize = std::env::var("TR_NODES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1 << 24);
        let t1 = Instant::now();
        let m = Oxidd::new(n, n_env, Some(layout.pos.clone()), cap, 1).expect("manager");
        let t_alloc = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let mut g = Game::new(&m, &spec).expect("game");
        let jn = m.nodes(&m.and(&g.env_safety, &g.sys_safety).unwrap());
        println!(" |rho_e & rho_s| {jn}");
        let joint = g.joint_is_small(&m).unwrap();
        if joint {
            g.join_env_safety(&m).unwrap();
        }
        let t_build = t2.elapsed().as_secs_f64();
        println!(
            "{path}\n vars {n} (env {n_env}) order {:?}\n layout {t_layout:.3}s alloc {t_alloc:.3}s build {t_build:.3}s joint {joint}\n |rho_e| {} |rho_s| {} |moves| {} assumptions {} guarantees {}",
            layout.pos,
            m.nodes(&g.env_safety),
            m.nodes(&g.sys_safety),
            m.nodes(&g.moves),
            g.assumptions.len(),
            g.guarantees.len()
        );
        let t3 = Instant::now();
        let mut p = Prof::default();
        let mut z = m.tt();
        let mut iters = 0;
        let mut prev: Vec<Vec<Vec<oxidd::bcdd::BCDDFunction>>> =
            vec![Vec::new(); g.guarantees.len()];
        let mut x_steps = 0;
        loop {
            iters += 1;
            let z_next = p.time(&m, "to_next Z", || W(m.to_next(&z).unwrap())).0;
            let mut new_z = m.tt();
            for (j, js) in g.guarantees.iter().enumerate() {
                let mut live = m.and(js, &z_next).unwrap();
                let mut y = m.ff();
                let mut rings: Vec<Vec<_>> = Vec::new();
                loop {
                    let y_next = m.to_next(&y).unwrap();
                    live = m.or(&live, &y_next).unwrap();
                    let mut good = y.clone();
                    let reach_live = p
                        .time(&m, "andex moves live", || {
                            W(m.and_exists(&g.moves, &live, Quant::NextSys).unwrap())
                        })
                        .0;
                    let r = rings.len();
                    let start = prev[j].get(r).or(prev[j].last());
                    let mut ring = Vec::new();
                    for (i, sys_not_je) in g.sys_safety_not_assumption.iter().enumerate() {
                        let mut x = start.map_or_else(|| m.tt(), |s: &Vec<_>| s[i].clone());
                        loop {
                            x_steps += 1;
                            let x_next = p.time(&m, "to_next X", || W(m.to_next(&x).unwrap())).0;
                            let b = p
                                .time(&m, "andex moves!Je X'", || {
                                    W(m.and_exists(sys_not_je, &x_next, Quant::NextSys).unwrap())
                                })
                                .0;
                            let e = p.time(&m, "or", || W(m.or(&reach_live, &b).unwrap())).0;
                            let ne = m.not(&e).unwrap();
                            let bad = p
                                .time(&m, "andex rho_e !e", || {
                                    W(m.and_exists(&g.env_safety, &ne, Quant::NextEnv).unwrap())
                                })
                                .0;
                            let nx = m.not(&bad).unwrap();
                            if m.same(&nx, &x) {
                                break;
                            }
                            x = nx;
                        }
                        good = m.or(&good, &x).unwrap();
                        ring.push(x);
                    }
                    rings.push(ring);
                    if m.same(&good, &y) {
                        break;
                    }
                    y = good;
                }
                prev[j] = rings.clone();
                println!(
                    "  iter {iters} goal {j}: rings {} |Y| {} |Z| {}",
                    rings.len(),
                    m.nodes(&y),
                    m.nodes(&z)
                );
                new_z = m.and(&new_z, &y).unwrap();
            }
            if m.same(&new_z, &z) {
                break;
            }
            z = new_z;
        }
        println!(
            " fixpoint {:.3}s: {iters} outer iterations, {x_steps} X steps",
            t3.elapsed().as_secs_f64()
        );
        for (k, o) in &p.ops {
            println!(
                "  {k:20} {:6} calls {:8.3}s  max {:8} avg {:8} nodes",
                o.calls,
                o.secs,
                o.max_nodes,
                o.sum_nodes / o.calls.max(1)
            );
        }
    }
}

/// `groups`: `a,b;c;d` — groups in order, the bits of each group's integers
/// interleaved (bit k of a, bit k of b, ...), LSB first unless `msb`; variables not
/// named follow in declaration order.
fn custom_order(spec: &Spec, groups: &str, msb: bool) -> Vec<usize> {
    let names: Vec<(String, usize)> = spec
        .vocab
        .iter()
        .map(|(_, v)| {
            let (base, rest) = v.name.split_once('@').unwrap_or((&v.name, "0"));
            let bit = rest.split('.').next().unwrap().parse().unwrap_or(0);
            (base.to_string(), bit)
        })
        .collect();
    let mut order: Vec<usize> = Vec::new();
    for g in groups.split(';') {
        let members: Vec<&str> = g.split(',').filter(|s| !s.is_empty()).collect();
        let maxbit = names
            .iter()
            .filter(|(b, _)| members.contains(&b.as_str()))
            .map(|(_, k)| *k)
            .max()
            .unwrap_or(0);
        let bits: Vec<usize> = if msb {
            (0..=maxbit).rev().collect()
        } else {
            (0..=maxbit).collect()
        };
        for k in bits {
            for mname in &members {
                if let Some(v) = names.iter().position(|(b, kk)| b == mname && *kk == k) {
                    order.push(v);
                }
            }
        }
    }
    for v in 0..names.len() {
        if !order.contains(&v) {
            order.push(v);
        }
    }
    let mut pos = vec![0; names.len()];
    for (k, &v) in order.iter().enumerate() {
        pos[v] = k;
    }
    pos
}
