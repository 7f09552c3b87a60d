//! Serialized FMU states that pass the checksum but were tampered with: the parser behind the
//! SHA-256 must refuse what it cannot restore, and whatever it accepts must be a state the
//! instance can live in.
//!
//! Valid states are taken in every machine state (instantiated, initialization mode, after
//! steps with the observer, terminated, error), their bodies mutated (a byte set, a bit
//! flipped, the machine-state byte replaced, bytes cut or appended) and re-signed with
//! SHA-256 (the checksum is not a secret: any host can compute it). Properties:
//! - fmi2DeSerializeFMUstate answers fmi2OK or fmi2Error, with a line naming the call on error;
//!   every other call fmi2OK, fmi2Warning or fmi2Error, explained likewise;
//! - an accepted state re-serializes into bytes that are accepted again and serialize to
//!   themselves (one normalisation at most: bytes the format ignores may be dropped);
//! - after fmi2SetFMUstate with it, a master's usual calls (get all outputs, the status, a
//!   step at the restored communication point, terminate, reset) never report an internal
//!   error and never return anything but fmi2OK or fmi2Error.
//!
//! `FMU_FUZZ_CASES` scales the budget (default 300 here too).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod robust_support;

use controller_fmu::fmi2;
use fmi::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use robust_support::{output_vrs, vr, Host, LogLine};
use sha2::{Digest, Sha256};
use std::cell::Cell;

const H: f64 = 0.05;

fn call_ok(host: &mut Host, name: &str, status: fmi2Status) -> Vec<LogLine> {
    let log = host.log();
    assert!(
        [fmi2Status::OK, fmi2Status::Warning, fmi2Status::Error].contains(&status),
        "{name} returned {status:?}: {log:?}"
    );
    for l in &log {
        assert!(
            !l.message.contains("internal error"),
            "{name}: internal error: {log:?}"
        );
    }
    // fmi2Error and fmi2Warning are explained by a line of that status naming the call.
    if status != fmi2Status::OK {
        assert!(
            log.iter()
                .any(|l| l.status == status.0 && l.message.starts_with(name)),
            "{name} returned {status:?} without a line naming it: {log:?}"
        );
    } else {
        assert!(log.iter().all(|l| l.status == 0), "{name}: {log:?}");
    }
    log
}

fn set_reals(host: &mut Host, vrs: &[u32], values: &[f64]) {
    // SAFETY: a live instance, arrays of vrs.len() elements.
    let s = unsafe { fmi2::fmi2SetReal(host.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
    call_ok(host, "fmi2SetReal", s);
}

/// Valid serialized states in every machine state.
fn seeds() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut host = Host::new("seed", false);
    out.push(host.state_bytes());
    // SAFETY: a live instance throughout; arrays of the given lengths.
    unsafe {
        let observer = [1i32];
        fmi2::fmi2SetBoolean(host.c, &vr("use_observer"), 1, observer.as_ptr());
        fmi2::fmi2SetupExperiment(host.c, 0, 0.0, 0.5, 0, 0.0);
        fmi2::fmi2EnterInitializationMode(host.c);
        out.push(host.state_bytes());
        fmi2::fmi2ExitInitializationMode(host.c);
        let valid = [1i32, 1];
        let valid_vrs = [vr("nbr[1].valid"), vr("nbr[2].valid")];
        fmi2::fmi2SetBoolean(host.c, valid_vrs.as_ptr(), 2, valid.as_ptr());
        for n in 0..12 {
            let t = 0.5 + n as f64 * H;
            set_reals(
                &mut host,
                &[
                    "x", "y", "course", "nbr[1].x", "nbr[1].y", "nbr[2].x", "nbr[2].y",
                ]
                .map(vr),
                &[t, 0.1 * t, 0.2, 3.0 + t, -1.0, -2.0, 4.0 - t],
            );
            assert_eq!(fmi2::fmi2DoStep(host.c, t, H, 1), fmi2Status::OK);
        }
        host.log();
        out.push(host.state_bytes());
        fmi2::fmi2Terminate(host.c);
        out.push(host.state_bytes());
    }
    // The error state: the Euler observer at K2 = 1e4 diverges.
    let mut host = Host::diverging("diverging");
    // SAFETY: as above.
    unsafe {
        let mut n = 0;
        while fmi2::fmi2DoStep(host.c, n as f64 * H, H, 1) == fmi2Status::OK {
            set_reals(
                &mut host,
                &[vr("nbr[1].x"), vr("nbr[1].y")],
                &[(n as f64).sin(), 1.0],
            );
            n += 1;
            assert!(n < 10_000, "never diverged");
        }
    }
    host.log();
    out.push(host.state_bytes());
    out
}

#[derive(Clone, Debug)]
enum Mutation {
    SetByte(usize, u8),
    FlipBit(usize, u8),
    /// The machine-state byte (after magic, version, GUID) replaced.
    MachineState(u8),
    Cut(usize),
    Append(Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let small = prop::sample::select(vec![0u8, 1, 2, 3, 4, 8, 16, 0x7f, 0x80, 0xff]);
    prop_oneof![
        4 => (any::<usize>(), prop_oneof![small.clone(), any::<u8>()])
            .prop_map(|(p, v)| Mutation::SetByte(p, v)),
        2 => (any::<usize>(), 0..8u8).prop_map(|(p, b)| Mutation::FlipBit(p, b)),
        2 => small.prop_map(Mutation::MachineState),
        1 => any::<usize>().prop_map(Mutation::Cut),
        1 => prop::collection::vec(any::<u8>(), 1..16).prop_map(Mutation::Append),
    ]
}

/// Apply the mutations to the body and sign it again.
fn tamper(bytes: &[u8], mutations: &[Mutation]) -> Vec<u8> {
    let mut body = bytes[..bytes.len() - 32].to_vec();
    let guid_len = u32::from_le_bytes(body[12..16].try_into().unwrap()) as usize;
    for m in mutations {
        let n = body.len().max(1);
        match m {
            Mutation::SetByte(p, v) if !body.is_empty() => body[p % n] = *v,
            Mutation::FlipBit(p, b) if !body.is_empty() => body[p % n] ^= 1 << b,
            Mutation::MachineState(v) if body.len() > 16 + guid_len => body[16 + guid_len] = *v,
            Mutation::Cut(k) => body.truncate(k % n),
            Mutation::Append(extra) => body.extend_from_slice(extra),
            _ => {}
        }
    }
    let digest = Sha256::digest(&body);
    body.extend_from_slice(&digest);
    body
}

/// Deserialize `bytes` into `host`: the state, or None when refused (checked).
fn deserialize(host: &mut Host, bytes: &[u8]) -> Option<fmi2FMUstate> {
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: a live instance, a buffer of bytes.len() bytes, a pointer to a local.
    let s = unsafe {
        fmi2::fmi2DeSerializeFMUstate(host.c, bytes.as_ptr() as *const _, bytes.len(), &mut state)
    };
    call_ok(host, "fmi2DeSerializeFMUstate", s);
    (s == fmi2Status::OK).then_some(state)
}

fn serialize(host: &mut Host, state: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    // SAFETY: a live instance, one of its states, a pointer to a local, a buffer of `size`.
    unsafe {
        let s = fmi2::fmi2SerializedFMUstateSize(host.c, state, &mut size);
        call_ok(host, "fmi2SerializedFMUstateSize", s);
        let mut bytes = vec![0u8; size];
        let s = fmi2::fmi2SerializeFMUstate(host.c, state, bytes.as_mut_ptr() as *mut _, size);
        call_ok(host, "fmi2SerializeFMUstate", s);
        assert_eq!(s, fmi2Status::OK);
        bytes
    }
}

/// A master's usual calls on an instance in an unknown state.
fn exercise(host: &mut Host) {
    let outputs = output_vrs();
    let mut values = vec![0.0; outputs.len()];
    let mut t = f64::NAN;
    // SAFETY: a live instance; arrays of the given lengths; pointers to locals.
    unsafe {
        let s = fmi2::fmi2GetReal(host.c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr());
        call_ok(host, "fmi2GetReal", s);
        let s = fmi2::fmi2GetRealStatus(host.c, fmi2StatusKind::LastSuccessfulTime, &mut t);
        call_ok(host, "fmi2GetRealStatus", s);
        let t = if s == fmi2Status::OK { t } else { 0.0 };
        for n in 0..3 {
            let s = fmi2::fmi2DoStep(host.c, t + n as f64 * H, H, 1);
            call_ok(host, "fmi2DoStep", s);
        }
        let s = fmi2::fmi2Terminate(host.c);
        call_ok(host, "fmi2Terminate", s);
        let s = fmi2::fmi2Reset(host.c);
        call_ok(host, "fmi2Reset", s);
        assert_eq!(s, fmi2Status::OK);
    }
}

/// Every state the FMU serializes, in every machine state (the error state after a
/// divergence included), it reads back, and re-serializes to the same bytes.
#[test]
fn every_serialized_state_reads_back() {
    for (k, bytes) in seeds().iter().enumerate() {
        let mut host = Host::new("reader", false);
        let state = deserialize(&mut host, bytes)
            .unwrap_or_else(|| panic!("seed {k}: the FMU refused its own serialized state"));
        assert_eq!(&serialize(&mut host, state), bytes, "seed {k}");
    }
}

#[test]
fn tampered_states_are_refused_or_livable() {
    let cases: u32 = std::env::var("FMU_FUZZ_CASES")
        .ok()
        .map_or(300, |c| c.parse().expect("FMU_FUZZ_CASES"));
    let seeds = seeds();
    assert_eq!(seeds.len(), 5);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let (accepted, refused) = (Cell::new(0u32), Cell::new(0u32));
    let strategy = (0..seeds.len(), prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(seed, mutations)| {
        let bytes = tamper(&seeds[seed], &mutations);
        let mut host = Host::new("tampered", false);
        let Some(state) = deserialize(&mut host, &bytes) else {
            refused.set(refused.get() + 1);
            return Ok(());
        };
        accepted.set(accepted.get() + 1);
        let once = serialize(&mut host, state);
        let again = deserialize(&mut host, &once).expect("a re-serialized state is refused");
        prop_assert_eq!(&serialize(&mut host, again), &once);
        // SAFETY: a live instance and its state.
        let s = unsafe { fmi2::fmi2SetFMUstate(host.c, state) };
        call_ok(&mut host, "fmi2SetFMUstate", s);
        prop_assert_eq!(s, fmi2Status::OK);
        exercise(&mut host);
        Ok(())
    });
    println!(
        "tampered FMU states: {} accepted, {} refused",
        accepted.get(),
        refused.get()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(accepted.get() > 0 && refused.get() > 0);
}
