//! A property-based fuzzer over fmi2 call sequences (misuse of the FMU).
//!
//! Random sequences of all 34 calls on up to two instances, with random arguments: value
//! references valid, unknown and huge; step sizes zero, negative, NaN, infinite, huge and
//! tiny; communication points right, nearly right and wrong; values NaN, infinite and out of
//! range; NULL arrays with nvr = 0 and nvr > 0, NULL state pointers; FMU states of the
//! instance, of the other instance, freed ones and garbage; serialized states valid,
//! truncated, bit-flipped and random; bad fmi2Instantiate arguments; calls with a NULL
//! instance; calls after fmi2Terminate, after an error, and fmi2Reset anywhere. Nothing a
//! host cannot do without undefined behaviour: no freed instance, no dangling array, no
//! double free.
//!
//! Every call is checked against the model (robust_model): fmi2OK or fmi2Error as predicted,
//! never fmi2Discard; every error logged with a line naming the call; the illegal-sequence
//! line exactly where the standard's table forbids the call; no internal error; values read
//! back bit for bit; and after every successful fmi2DoStep all outputs equal those of the
//! plain `control::Controller` driven with the same inputs.
//!
//! Budget: `FMU_FUZZ_CASES` sequences (default 1000, a few seconds in release mode) of up to
//! `FMU_FUZZ_CHUNKS` chunks (default 25; a chunk is up to 12 random actions, a proper
//! initialisation, or up to 24 steps of a proper co-simulation loop); `FMU_FUZZ_SEED` picks
//! another deterministic seed.
//! A long run: `FMU_FUZZ_CASES=20000 cargo test --release -p controller_fmu --test
//! robust_fuzz -- --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod robust_actions;
mod robust_exec;
mod robust_exec_states;
mod robust_model;
mod robust_support;

use controller_fmu::fmi2;
use fmi::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use robust_actions::{Action, BadInstantiate, Resources};
use robust_exec::{check, exec, Shared, Slot};
use robust_model::{Expect, Model, Stats};
use robust_support::{file_uri, guid, instantiate, Host, InstantiateArgs};
use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::sync::OnceLock;

fn env_number(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(text) => text
            .parse()
            .unwrap_or_else(|_| panic!("{name} = {text:?} is not a whole number")),
        Err(_) => default,
    }
}

/// Resource directories for fmi2Instantiate: a config for 16, a broken config, a config out of
/// range, and a path without config (the names contain a space, so the URIs carry %20).
struct Fixtures {
    config16: String,
    broken: String,
    out_of_range: String,
    missing: String,
}

fn fixtures() -> &'static Fixtures {
    static F: OnceLock<Fixtures> = OnceLock::new();
    F.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("robust fuzz {}", std::process::id()));
        let dir = |name: &str, config: Option<&str>| {
            let d = root.join(name);
            std::fs::create_dir_all(&d).unwrap();
            if let Some(text) = config {
                std::fs::write(d.join("config.txt"), text).unwrap();
            }
            file_uri(&d)
        };
        Fixtures {
            config16: dir("ok16", Some(&fmi2::config::config_text(16))),
            broken: dir("broken", Some("max_vehicles = sixteen\n")),
            out_of_range: dir("range", Some("max_vehicles = 0\n")),
            missing: file_uri(&root.join("does not exist")),
        }
    })
}

fn fresh(resources: Resources, logging_on: bool, serial: u64) -> Slot {
    let f = fixtures();
    let location = match resources {
        Resources::None => None,
        Resources::Config16 => Some(CString::new(f.config16.as_str()).unwrap()),
        Resources::Missing => Some(CString::new(f.missing.as_str()).unwrap()),
    };
    // Names with % and non-ASCII: the FMU must never use them as a format.
    let name = CString::new(format!("vehicle %s%n {serial} \u{e9}")).unwrap();
    let guid = CString::new(guid()).unwrap();
    let mut host = Host::with(&name, &guid, location.as_deref(), logging_on);
    let log = host.log();
    assert!(log.iter().all(|l| l.status == 0 && l.format_ok), "{log:?}");
    Slot {
        host,
        model: Model::new(logging_on),
    }
}

/// A bad fmi2Instantiate: NULL, and (with a logger) an error line naming the call.
fn bad_instantiate(kind: BadInstantiate, stats: &mut Stats) {
    use BadInstantiate::*;
    let f = fixtures();
    let good_guid = CString::new(guid()).unwrap();
    let wrong_guid = c"{00000000-0000-0000-0000-000000000000}";
    let uri = |s: &str| CString::new(s).unwrap();
    let (not_file, other_host, bad_escape) = (
        uri("http://example.com/resources"),
        uri("file://otherhost/resources"),
        uri("file:///tmp/bad%zzescape"),
    );
    let (broken, range) = (uri(&f.broken), uri(&f.out_of_range));
    let mut args = InstantiateArgs {
        name: Some(c"bad"),
        fmu_type: fmi2Type::CoSimulation,
        guid: Some(good_guid.as_c_str()),
        resource_location: None,
        callbacks: true,
        logging_on: false,
    };
    let mut expected_text = "";
    match kind {
        WrongGuid => (args.guid, expected_text) = (Some(wrong_guid), "GUID"),
        ModelExchange => (args.fmu_type, expected_text) = (fmi2Type::ModelExchange, "fmuType"),
        UnknownType(t) => (args.fmu_type, expected_text) = (fmi2Type(t), "fmuType"),
        NullName => (args.name, expected_text) = (None, "instanceName"),
        NullGuid => (args.guid, expected_text) = (None, "fmuGUID"),
        NullCallbacks => args.callbacks = false,
        NotAFileUri => args.resource_location = Some(not_file.as_c_str()),
        OtherHost => args.resource_location = Some(other_host.as_c_str()),
        BadPercentEscape => args.resource_location = Some(bad_escape.as_c_str()),
        BrokenConfig => {
            (args.resource_location, expected_text) = (Some(broken.as_c_str()), "config.txt")
        }
        ConfigOutOfRange => {
            (args.resource_location, expected_text) = (Some(range.as_c_str()), "config.txt")
        }
    }
    match instantiate(&args) {
        Ok(host) => panic!("fmi2Instantiate accepted {kind:?}: {:?}", host.c),
        Err(log) => {
            if args.callbacks {
                check(
                    "fmi2Instantiate",
                    fmi2Status::Error,
                    Expect::Refused,
                    &log,
                    false,
                    stats,
                );
                assert!(
                    log.iter().any(|l| l.message.contains(expected_text)),
                    "{kind:?}: no mention of {expected_text:?} in {log:?}"
                );
            } else {
                assert!(log.is_empty());
                stats.calls += 1;
            }
        }
    }
}

/// Every call that takes an instance, with a NULL instance: fmi2Error (nothing to log to).
fn null_instance(which: usize) {
    let n = std::ptr::null_mut();
    let (mut r, mut i, mut b, mut st) = (0.0f64, 0i32, 0i32, std::ptr::null_mut());
    let mut size = 0usize;
    // SAFETY: NULL instances are refused before anything is read.
    let status = unsafe {
        match which % 20 {
            0 => fmi2::fmi2SetDebugLogging(n, 1, 0, std::ptr::null()),
            1 => fmi2::fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0),
            2 => fmi2::fmi2EnterInitializationMode(n),
            3 => fmi2::fmi2ExitInitializationMode(n),
            4 => fmi2::fmi2Terminate(n),
            5 => fmi2::fmi2Reset(n),
            6 => fmi2::fmi2GetReal(n, &18, 1, &mut r),
            7 => fmi2::fmi2GetInteger(n, &0, 1, &mut i),
            8 => fmi2::fmi2GetBoolean(n, &1, 1, &mut b),
            9 => fmi2::fmi2SetReal(n, &18, 1, &r),
            10 => fmi2::fmi2SetInteger(n, &0, 1, &i),
            11 => fmi2::fmi2SetBoolean(n, &1, 1, &b),
            12 => fmi2::fmi2GetFMUstate(n, &mut st),
            13 => fmi2::fmi2SetFMUstate(n, st),
            14 => fmi2::fmi2FreeFMUstate(n, &mut st),
            15 => fmi2::fmi2SerializedFMUstateSize(n, st, &mut size),
            16 => fmi2::fmi2DoStep(n, 0.0, 0.1, 1),
            17 => fmi2::fmi2CancelStep(n),
            18 => fmi2::fmi2GetRealStatus(n, fmi2StatusKind::LastSuccessfulTime, &mut r),
            _ => {
                fmi2::fmi2FreeInstance(n);
                fmi2Status::Error
            }
        }
    };
    assert_eq!(status, fmi2Status::Error, "NULL instance, call {which}");
}

fn run_sequence(actions: &[Action], stats: &mut Stats, serial: &mut u64) {
    let mut shared = Shared::new();
    let mut slots = [
        fresh(Resources::None, false, *serial),
        fresh(Resources::None, true, *serial + 1),
    ];
    *serial += 2;
    for action in actions {
        match action {
            Action::On(i, op) => {
                let (a, b) = slots.split_at_mut(1);
                let (mine, other) = if *i == 0 {
                    (&mut a[0], &b[0])
                } else {
                    (&mut b[0], &a[0])
                };
                exec(mine, &other.model, op, &mut shared);
            }
            Action::Recreate(i, resources, logging_on) => {
                // The FMU frees the instance's states with it: they become stale handles.
                let old =
                    std::mem::replace(&mut slots[*i], fresh(*resources, *logging_on, *serial));
                *serial += 1;
                shared
                    .stale
                    .extend(old.model.states.iter().map(|(a, _)| *a));
                drop(old);
                shared.stats.calls += 2;
            }
            Action::BadInstantiate(kind) => bad_instantiate(*kind, &mut shared.stats),
            Action::NullInstance(which) => {
                null_instance(*which);
                shared.stats.calls += 1;
            }
            Action::Platform => {
                let p = fmi2::fmi2GetTypesPlatform();
                // SAFETY: the FMU's static string.
                assert_eq!(unsafe { CStr::from_ptr(p) }, c"default");
                shared.stats.calls += 1;
            }
            Action::Version => {
                // SAFETY: the FMU's static string.
                assert_eq!(unsafe { CStr::from_ptr(fmi2::fmi2GetVersion()) }, c"2.0");
                shared.stats.calls += 1;
            }
        }
    }
    // Free every other state explicitly, leave the rest to fmi2FreeInstance.
    for slot in &mut slots {
        let states: Vec<usize> = slot.model.states.iter().map(|(a, _)| *a).collect();
        for (k, address) in states.into_iter().enumerate() {
            if k % 2 == 0 {
                let mut state = address as fmi2FMUstate;
                // SAFETY: a live state of this live instance.
                let status = unsafe { fmi2::fmi2FreeFMUstate(slot.host.c, &mut state) };
                let log = slot.host.log();
                check(
                    "fmi2FreeFMUstate",
                    status,
                    Expect::Ok,
                    &log,
                    true,
                    &mut shared.stats,
                );
                assert!(state.is_null());
                slot.model.free(address);
            }
        }
    }
    shared.stats.calls += 2;
    drop(slots);
    merge(stats, shared.stats);
}

fn merge(into: &mut Stats, from: Stats) {
    into.sequences += 1;
    into.calls += from.calls;
    into.ok += from.ok;
    into.warnings += from.warnings;
    into.illegal += from.illegal;
    into.refused += from.refused;
    into.steps_ok += from.steps_ok;
    into.steps_diverged += from.steps_diverged;
    into.reached_error += u64::from(from.steps_diverged > 0);
    into.outputs_compared += from.outputs_compared;
    into.states_restored += from.states_restored;
    for (k, v) in from.per_call {
        *into.per_call.entry(k).or_default() += v;
    }
}

#[test]
fn fuzz_fmi2_call_sequences() {
    let cases = env_number("FMU_FUZZ_CASES", 1000) as u32;
    let max_chunks = env_number("FMU_FUZZ_CHUNKS", 25) as usize;
    let seed = env_number("FMU_FUZZ_SEED", 7);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let stats = RefCell::new(Stats::default());
    let serial = RefCell::new(0u64);
    let result = runner.run(&robust_actions::sequence(max_chunks), |actions| {
        run_sequence(&actions, &mut stats.borrow_mut(), &mut serial.borrow_mut());
        Ok(())
    });
    let s = stats.into_inner();
    println!(
        "fmi2 fuzz (seed {seed}): {} sequences, {} calls: {} fmi2OK, {} fmi2Warning, {} illegal in \
         their state, {} refused arguments; {} successful fmi2DoStep with all outputs equal to the plain \
         Controller ({} compared), {} steps into the error state (in {} sequences), {} FMU \
         states restored",
        s.sequences,
        s.calls,
        s.ok,
        s.warnings,
        s.illegal,
        s.refused,
        s.steps_ok,
        s.outputs_compared,
        s.steps_diverged,
        s.reached_error,
        s.states_restored
    );
    let mut per_call: Vec<_> = s.per_call.iter().collect();
    per_call.sort();
    println!("calls per function: {per_call:?}");
    if let Err(e) = result {
        panic!("{e}");
    }
    // The budget must reach deep enough to mean something.
    assert!(s.sequences >= cases as u64);
    assert!(
        s.per_call.len() >= 30,
        "only {} functions called",
        s.per_call.len()
    );
    assert!(
        s.steps_ok > s.sequences,
        "too few successful steps: {}",
        s.steps_ok
    );
}

/// The model's value-reference layout (from the documentation) is the FMU's variable table.
#[test]
fn model_layout_is_the_variable_table() {
    let table = fmi2::VariableTable::new(16).unwrap();
    assert_eq!(table.variables().len() as u32, robust_model::N_VARS);
    for vr in 0..robust_model::N_VARS {
        let v = table.get(vr).unwrap();
        let mine = robust_model::var(vr).unwrap();
        assert_eq!(v.name, robust_model::name(mine), "vr {vr}");
        let ty = match robust_model::ty(mine) {
            robust_model::Ty::Real => "Real",
            robust_model::Ty::Integer => "Integer",
            robust_model::Ty::Boolean => "Boolean",
        };
        assert_eq!(v.ty().fmi2_name(), ty, "vr {vr}");
    }
    assert!(robust_model::var(robust_model::N_VARS).is_none());
}
