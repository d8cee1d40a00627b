//! GenBuf, the generalised buffer of JCSS 2012 (§8): `n` senders hand data to the
//! buffer by four-phase handshakes (`StoB_REQ_i` in, `BtoS_ACK_i` out), the buffer
//! stores it in a FIFO (`ENQ`, `DEQ` out; `FULL`, `EMPTY` in; `SLC` selects the
//! sender enqueued) and passes it on to two receivers, served in turn (`BtoR_REQ_j`
//! out, `RtoB_ACK_j` in).
//!
//! Non-GR(1) properties use deterministic monitors over system variables: `may0`,
//! `may1` (the receivers' requests rise alternately) and `stG12` (a non-empty FIFO
//! is eventually dequeued).

use super::{any_equal, ClassicError, Instance};
use std::fmt::Write;

/// Sender counts of `benches/classic`.
pub(super) const LADDER: &[usize] = &[2, 3, 4, 5, 8, 10, 12, 16];

/// The buffer for `senders` senders (1 to 32).
pub fn genbuf(senders: usize) -> Result<Instance, ClassicError> {
    if !(1..=32).contains(&senders) {
        return Err(ClassicError::BadParameters {
            family: "genbuf",
            reason: "the number of senders must be 1 to 32".into(),
        });
    }
    Ok(Instance::by_sections(
        format!("genbuf_{senders}"),
        senders,
        &[
            declarations,
            environment,
            system_init,
            system_trans,
            system_liveness,
        ],
    ))
}

/// The [INPUT] and [OUTPUT] sections for `n` senders.
fn declarations(t: &mut String, n: usize) {
    let _ = writeln!(t, "[INPUT]");
    for i in 0..n {
        let _ = writeln!(t, "StoB_REQ{i}");
    }
    let _ = writeln!(t, "RtoB_ACK0\nRtoB_ACK1\nFULL\nEMPTY");
    let _ = writeln!(t, "\n[OUTPUT]");
    for i in 0..n {
        let _ = writeln!(t, "BtoS_ACK{i}");
    }
    let _ = writeln!(t, "BtoR_REQ0\nBtoR_REQ1\nmay0\nmay1\nENQ\nDEQ\nstG12");
    let _ = writeln!(t, "SLC:0...{}", n - 1);
}

/// The environment's sections: initial state, A1, A3, A4, the FIFO and A2.
fn environment(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[ENV_INIT]");
    for i in 0..n {
        let _ = writeln!(t, "!StoB_REQ{i}");
    }
    let _ = writeln!(t, "!RtoB_ACK0\n!RtoB_ACK1\n!FULL\nEMPTY");
    let _ = writeln!(t, "\n[ENV_TRANS]");
    for i in 0..n {
        // A1: a sender keeps requesting until acknowledged, then withdraws.
        let _ = writeln!(t, "(StoB_REQ{i} & !BtoS_ACK{i}) -> StoB_REQ{i}'");
        let _ = writeln!(t, "BtoS_ACK{i} -> !StoB_REQ{i}'");
    }
    for j in 0..2 {
        // A3, A4: a receiver acknowledges only requests, and holds it while requested.
        let _ = writeln!(t, "!BtoR_REQ{j} -> !RtoB_ACK{j}'");
        let _ = writeln!(t, "(BtoR_REQ{j} & RtoB_ACK{j}) -> RtoB_ACK{j}'");
    }
    // The FIFO: fills only by ENQ, empties only by DEQ, still otherwise.
    let _ = writeln!(t, "(ENQ & !DEQ) -> !EMPTY'");
    let _ = writeln!(t, "(DEQ & !ENQ) -> !FULL'");
    let _ = writeln!(
        t,
        "(ENQ <-> DEQ) -> ((FULL' <-> FULL) & (EMPTY' <-> EMPTY))"
    );
    // A2: receivers answer requests.
    let _ = writeln!(
        t,
        "\n[ENV_LIVENESS]\nBtoR_REQ0 <-> RtoB_ACK0\nBtoR_REQ1 <-> RtoB_ACK1"
    );
}

/// The system's initial state.
fn system_init(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[SYS_INIT]");
    for i in 0..n {
        let _ = writeln!(t, "!BtoS_ACK{i}");
    }
    let _ = writeln!(
        t,
        "!BtoR_REQ0\n!BtoR_REQ1\nmay0\nmay1\n!ENQ\n!DEQ\n!stG12\nSLC = 0"
    );
}

/// The system's safety: G2 to G11 and the monitors.
fn system_trans(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[SYS_TRANS]");
    for i in 0..n {
        // G2, G3: no acknowledgement before a request; G4: held while requested.
        let _ = writeln!(t, "(!StoB_REQ{i} & StoB_REQ{i}') -> !BtoS_ACK{i}'");
        let _ = writeln!(t, "(!BtoS_ACK{i} & !StoB_REQ{i}) -> !BtoS_ACK{i}'");
        let _ = writeln!(t, "(BtoS_ACK{i} & StoB_REQ{i}) -> BtoS_ACK{i}'");
        // G5: one sender at a time.
        for k in i + 1..n {
            let _ = writeln!(t, "!BtoS_ACK{i}' | !BtoS_ACK{k}'");
        }
    }
    for j in 0..2 {
        // G6, G8: a request to a receiver is held until, and dropped after, its answer.
        let _ = writeln!(t, "(BtoR_REQ{j} & !RtoB_ACK{j}) -> BtoR_REQ{j}'");
        let _ = writeln!(t, "RtoB_ACK{j} -> !BtoR_REQ{j}'");
        // G7: receivers in turn: a request rises only when it is that receiver's turn.
        let o = 1 - j;
        let _ = writeln!(t, "(!BtoR_REQ{j} & BtoR_REQ{j}') -> may{j}");
        let _ = writeln!(
            t,
            "may{j}' <-> ((may{j} & !(!BtoR_REQ{j} & BtoR_REQ{j}')) | (!BtoR_REQ{o} & BtoR_REQ{o}'))"
        );
    }
    let _ = writeln!(t, "!BtoR_REQ0' | !BtoR_REQ1'");
    // G9: ENQ exactly when an acknowledgement rises, SLC naming that sender.
    let rises: Vec<String> = (0..n)
        .map(|i| format!("(!BtoS_ACK{i} & BtoS_ACK{i}')"))
        .collect();
    let _ = writeln!(t, "ENQ' <-> ({})", rises.join(" | "));
    for (i, rise) in rises.iter().enumerate() {
        let _ = writeln!(t, "{rise} -> ({})", any_equal("SLC'", &[i]));
    }
    // G10: DEQ exactly when a receiver's acknowledgement falls.
    let _ = writeln!(
        t,
        "DEQ' <-> ((RtoB_ACK0 & !RtoB_ACK0') | (RtoB_ACK1 & !RtoB_ACK1'))"
    );
    // G11: no ENQ into a full FIFO unless dequeuing, no DEQ from an empty one.
    let _ = writeln!(t, "(FULL' & !DEQ') -> !ENQ'");
    let _ = writeln!(t, "EMPTY' -> !DEQ'");
    // G12 monitor: data waits in the FIFO since the last DEQ.
    let _ = writeln!(t, "stG12' <-> (!DEQ & (stG12 | !EMPTY))");
}

/// The system's liveness: G1 and G12.
fn system_liveness(t: &mut String, n: usize) {
    let _ = writeln!(t, "\n[SYS_LIVENESS]");
    for i in 0..n {
        // G1: every request is acknowledged.
        let _ = writeln!(t, "StoB_REQ{i} <-> BtoS_ACK{i}");
    }
    let _ = writeln!(t, "!stG12");
}
