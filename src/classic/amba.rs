//! The AMBA AHB bus arbiter for `n` masters (JCSS 2012, §8): the environment drives
//! the masters' requests (`hbusreq_i`, locked requests `hlock_i`), the burst type
//! (`hburst0`, `hburst1`: 00 incremental, 10 four-beat, else single) and the slaves'
//! `hready`; the arbiter grants the bus (`hgrant_i`), names the owner (`hmaster`),
//! marks locked transfers (`hmastlock`, `locked`), and starts transfers (`start`).
//!
//! The LTL properties that are not GR(1) are written with deterministic monitors
//! over system variables, as in the paper: `stA1` (an incremental locked burst ends:
//! `G(hmastlock ∧ INCR → X F ¬busreq)`, the environment's liveness), `stG2` (no new
//! transfer while such a burst's master requests), `stG3` (the beats left of a
//! four-beat burst) and `stG10_i` (no grant to master `i > 0` without a request).

use super::{ClassicError, Instance};
use std::fmt::Write;

/// Master counts of `benches/classic`.
pub(super) const LADDER: &[usize] = &[2, 3, 4];

/// The arbiter for `masters` masters (2 to 16).
pub fn amba(masters: usize) -> Result<Instance, ClassicError> {
    if !(2..=16).contains(&masters) {
        return Err(ClassicError::BadParameters {
            family: "amba",
            reason: "the number of masters must be 2 to 16".into(),
        });
    }
    Ok(Instance::by_sections(
        format!("amba_{masters}"),
        masters,
        &[
            declarations,
            environment,
            system_init,
            system_trans,
            system_liveness,
        ],
    ))
}

/// The [INPUT] and [OUTPUT] sections for `n` masters, monitors included.
fn declarations(t: &mut String, n: usize) {
    let _ = writeln!(t, "[INPUT]\nhready\nhburst0\nhburst1");
    for i in 0..n {
        let _ = writeln!(t, "hbusreq{i}\nhlock{i}");
    }
    let _ = writeln!(t, "\n[OUTPUT]\nhmaster:0...{}", n - 1);
    let _ = writeln!(t, "hmastlock\nstart\ndecide\nlocked\nbusreq");
    for i in 0..n {
        let _ = writeln!(t, "hgrant{i}");
    }
    let _ = writeln!(t, "stA1\nstG2\nstG3:0...4");
    for i in 1..n {
        let _ = writeln!(t, "stG10_{i}");
    }
}

/// The environment's sections: initial state, A3, and A1 and A2 as liveness.
fn environment(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[ENV_INIT]\n!hready\n!hburst0\n!hburst1");
    for i in 0..n {
        let _ = writeln!(t, "!hbusreq{i}\n!hlock{i}");
    }
    let _ = writeln!(t, "\n[ENV_TRANS]");
    for i in 0..n {
        // A3: a locked request is a request.
        let _ = writeln!(t, "hlock{i}' -> hbusreq{i}'");
    }
    // A2: slaves are ready infinitely often; A1 through its monitor.
    let _ = writeln!(t, "\n[ENV_LIVENESS]\nhready\n!stA1");
}

/// The system's initial state: master 0 granted and owning the bus.
fn system_init(t: &mut String, n: usize) {
    let _ = writeln!(
        t,
        "\n[SYS_INIT]\nhmaster = 0\n!hmastlock\nstart\ndecide\n!locked\n!busreq"
    );
    let _ = writeln!(t, "hgrant0");
    for i in 1..n {
        let _ = writeln!(t, "!hgrant{i}\n!stG10_{i}");
    }
    let _ = writeln!(t, "!stA1\n!stG2\nstG3 = 0");
}

/// The system's safety: G1 to G8, G10 and the monitors.
fn system_trans(t: &mut String, n: usize) {
    let incr = "(!hburst0 & !hburst1)";
    let burst4 = "(hburst0 & !hburst1)";
    let _ = writeln!(t, "\n[SYS_TRANS]");
    // busreq is the owner's request.
    for i in 0..n {
        let _ = writeln!(t, "hmaster' = {i} -> (busreq' <-> hbusreq{i}')");
    }
    // Monitor of A1: an incremental locked burst is pending until its master lets go.
    let _ = writeln!(t, "stA1' <-> ((hmastlock & {incr}) | (stA1 & busreq))");
    // G1: a transfer starts only when the slave is ready.
    let _ = writeln!(t, "!hready -> !start'");
    // G2: once an incremental locked burst started, no start while its master requests.
    let _ = writeln!(
        t,
        "stG2' <-> ((hmastlock & {incr} & start) | (stG2 & busreq))"
    );
    let _ = writeln!(t, "(stG2' & busreq') -> !start'");
    // G3: a four-beat locked burst is not interrupted before four ready beats.
    let go4 = format!("(hmastlock & {burst4} & start)");
    let _ = writeln!(t, "(stG3 = 0 & {go4} & hready) -> stG3' = 3");
    let _ = writeln!(t, "(stG3 = 0 & {go4} & !hready) -> stG3' = 4");
    let _ = writeln!(t, "(stG3 = 0 & !{go4}) -> stG3' = 0");
    for k in 1..=4 {
        let _ = writeln!(t, "(stG3 = {k} & hready) -> stG3' = {}", k - 1);
        let _ = writeln!(t, "(stG3 = {k} & !hready) -> stG3' = {k}");
    }
    let _ = writeln!(t, "stG3' != 0 -> !start'");
    for i in 0..n {
        // G4: on a ready slave the granted master becomes the owner.
        let _ = writeln!(t, "hready -> (hgrant{i} <-> hmaster' = {i})");
    }
    // G5: on a ready slave the lock decided becomes the transfer's lock.
    let _ = writeln!(t, "hready -> (locked <-> hmastlock')");
    // G6: owner and lock change only when a transfer starts.
    let _ = writeln!(
        t,
        "!start' -> (hmaster' = hmaster & (hmastlock' <-> hmastlock))"
    );
    for i in 0..n {
        // G7: at a decision the lock follows the granted master's lock request.
        let _ = writeln!(t, "(decide & hgrant{i}') -> (hlock{i} <-> locked')");
    }
    for i in 0..n {
        // G8: grants change only at decisions.
        let _ = writeln!(t, "!decide -> (hgrant{i}' <-> hgrant{i})");
    }
    let _ = writeln!(t, "!decide -> (locked' <-> locked)");
    for i in 1..n {
        // G10: no grant to master i without a request since it last lost the grant.
        let _ = writeln!(t, "stG10_{i}' <-> ((stG10_{i} | !hgrant{i}) & !hbusreq{i})");
        let _ = writeln!(t, "(stG10_{i}' & !hbusreq{i}') -> !hgrant{i}'");
    }
    // G10: nobody requesting at a decision, the default master 0 gets the bus.
    let idle = (0..n)
        .map(|i| format!("!hbusreq{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let _ = writeln!(t, "(decide & {idle}) -> hgrant0'");
}

/// The system's liveness: G2, G3 and G9.
fn system_liveness(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[SYS_LIVENESS]\n!stG2\nstG3 = 0");
    for i in 0..n {
        // G9: every request is eventually served.
        let _ = writeln!(t, "!hbusreq{i} | hmaster = {i}");
    }
}
