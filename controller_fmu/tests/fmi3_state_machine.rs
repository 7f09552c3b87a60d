//! The FMI 3.0 export: every call in every reachable state against the co-simulation state
//! machine of FMI 3.0 (section 4.2), written out here independently of the FMU's own table;
//! an illegal call returns fmi3Error and logs naming the call and the state; random call
//! sequences never crash, never return anything but fmi3OK or fmi3Error, and an instance
//! refused a call carries on; FMU states round-trip through serialization.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;

use controller_fmu::fmi2::VariableTable;
use controller_fmu::fmi3;
use fmi::fmi3::*;
use rand::{Rng, SeedableRng};

/// The messages one instance logged: (status, category, message).
type Log = Mutex<Vec<(i32, String, String)>>;

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: env is the Log the test passed; the strings are NUL-terminated.
    unsafe {
        let log = &*(env as *const Log);
        let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        log.lock()
            .unwrap()
            .push((status.0, text(category), text(message)));
    }
}

/// One instance with its log, freed on drop.
struct Fmu3 {
    c: fmi3Instance,
    log: Box<Log>,
}

impl Fmu3 {
    fn new() -> Fmu3 {
        let table = VariableTable::new(3).unwrap();
        Self::try_new(table.guid(), false, false).expect("instantiate")
    }

    fn try_new(token: &str, event_mode: bool, early_return: bool) -> Result<Fmu3, Vec<String>> {
        let log: Box<Log> = Box::default();
        let name = CString::new("vehicle").unwrap();
        let token = CString::new(token).unwrap();
        // A resource path without config.txt: the default group size of 16, so use the
        // table for 16 when a test wants the real token.
        // SAFETY: NUL-terminated strings alive across the call; the log outlives the instance.
        let c = unsafe {
            fmi3::fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                fmi3False,
                fmi3True,
                event_mode as fmi3Boolean,
                early_return as fmi3Boolean,
                ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log_message),
                None,
            )
        };
        let fmu = Fmu3 { c, log };
        if c.is_null() {
            Err(fmu.messages())
        } else {
            Ok(fmu)
        }
    }

    fn messages(&self) -> Vec<String> {
        std::mem::take(&mut *self.log.lock().unwrap())
            .into_iter()
            .map(|(_, _, m)| m)
            .collect()
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { fmi3::fmi3FreeInstance(self.c) };
        self.c = ptr::null_mut();
    }
}

fn token16() -> String {
    VariableTable::new(16).unwrap().guid().to_owned()
}

fn instance() -> Fmu3 {
    Fmu3::try_new(&token16(), false, false).expect("instantiate")
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum S {
    Instantiated,
    Init,
    Step,
    Terminated,
}

const STATES: [S; 4] = [S::Instantiated, S::Init, S::Step, S::Terminated];

fn enter_init(f: &Fmu3) -> fmi3Status {
    // SAFETY: live instance.
    unsafe { fmi3::fmi3EnterInitializationMode(f.c, fmi3False, 0.0, 0.0, fmi3True, 10.0) }
}

fn do_step(f: &Fmu3, t: f64, h: f64) -> fmi3Status {
    let (mut a, mut b, mut c, mut last) = (7u8, 7u8, 7u8, f64::NAN);
    // SAFETY: live instance, out-pointers to locals.
    let s = unsafe { fmi3::fmi3DoStep(f.c, t, h, fmi3True, &mut a, &mut b, &mut c, &mut last) };
    if s == fmi3Status::OK {
        assert_eq!((a, b, c, last), (0, 0, 0, t + h), "the flags of fmi3DoStep");
    }
    s
}

fn in_state(s: S) -> Fmu3 {
    let f = instance();
    if s != S::Instantiated {
        assert_eq!(enter_init(&f), fmi3Status::OK);
    }
    if matches!(s, S::Step | S::Terminated) {
        // SAFETY: live instance.
        assert_eq!(
            unsafe { fmi3::fmi3ExitInitializationMode(f.c) },
            fmi3Status::OK
        );
    }
    if s == S::Terminated {
        // SAFETY: live instance.
        assert_eq!(unsafe { fmi3::fmi3Terminate(f.c) }, fmi3Status::OK);
    }
    f.messages();
    f
}

/// (call, the states the standard allows it in for this FMU, whether a legal call succeeds,
/// the call with harmless arguments)
type Case = (&'static str, &'static [S], bool, fn(&Fmu3) -> fmi3Status);

fn cases() -> Vec<Case> {
    use S::*;
    const ALL: &[S] = &[Instantiated, Init, Step, Terminated];
    const GET: &[S] = &[Init, Step, Terminated];
    const SET: &[S] = &[Instantiated, Init, Step];
    const NEVER: &[S] = &[];
    // SAFETY (every unsafe block): a live instance; NULL arrays only with zero lengths;
    // out-pointers to locals.
    vec![
        ("fmi3SetDebugLogging", ALL, true, |f| unsafe {
            fmi3::fmi3SetDebugLogging(f.c, fmi3True, 0, ptr::null())
        }),
        (
            "fmi3EnterInitializationMode",
            &[Instantiated],
            true,
            enter_init,
        ),
        ("fmi3ExitInitializationMode", &[Init], true, |f| unsafe {
            fmi3::fmi3ExitInitializationMode(f.c)
        }),
        ("fmi3Terminate", &[Step], true, |f| unsafe {
            fmi3::fmi3Terminate(f.c)
        }),
        ("fmi3Reset", ALL, true, |f| unsafe { fmi3::fmi3Reset(f.c) }),
        ("fmi3GetFloat64", GET, true, |f| unsafe {
            fmi3::fmi3GetFloat64(f.c, ptr::null(), 0, ptr::null_mut(), 0)
        }),
        ("fmi3GetInt32", GET, true, |f| unsafe {
            fmi3::fmi3GetInt32(f.c, ptr::null(), 0, ptr::null_mut(), 0)
        }),
        ("fmi3GetBoolean", GET, true, |f| unsafe {
            fmi3::fmi3GetBoolean(f.c, ptr::null(), 0, ptr::null_mut(), 0)
        }),
        ("fmi3SetFloat64", SET, true, |f| unsafe {
            fmi3::fmi3SetFloat64(f.c, ptr::null(), 0, ptr::null(), 0)
        }),
        ("fmi3SetInt32", SET, true, |f| unsafe {
            fmi3::fmi3SetInt32(f.c, ptr::null(), 0, ptr::null(), 0)
        }),
        ("fmi3SetBoolean", SET, true, |f| unsafe {
            fmi3::fmi3SetBoolean(f.c, ptr::null(), 0, ptr::null(), 0)
        }),
        ("fmi3GetFMUState", ALL, true, |f| unsafe {
            let mut s: fmi3FMUState = ptr::null_mut();
            let status = fmi3::fmi3GetFMUState(f.c, &mut s);
            if status == fmi3Status::OK {
                assert_eq!(fmi3::fmi3FreeFMUState(f.c, &mut s), fmi3Status::OK);
            }
            status
        }),
        ("fmi3DoStep", &[Step], true, |f| do_step(f, 0.0, 0.05)),
        // Legal in these states, not provided by this FMU: fmi3Error, not illegal.
        ("fmi3GetDirectionalDerivative", GET, false, |f| unsafe {
            fmi3::fmi3GetDirectionalDerivative(
                f.c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null_mut(),
                0,
            )
        }),
        (
            "fmi3GetOutputDerivatives",
            &[Step, Terminated],
            false,
            |f| unsafe {
                fmi3::fmi3GetOutputDerivatives(f.c, ptr::null(), 0, ptr::null(), ptr::null_mut(), 0)
            },
        ),
        // Event Mode, Configuration Mode and clocks are never entered: illegal everywhere.
        ("fmi3EnterEventMode", NEVER, false, |f| unsafe {
            fmi3::fmi3EnterEventMode(f.c)
        }),
        ("fmi3EnterStepMode", NEVER, false, |f| unsafe {
            fmi3::fmi3EnterStepMode(f.c)
        }),
        ("fmi3UpdateDiscreteStates", NEVER, false, |f| unsafe {
            let mut b = [0u8; 5];
            let mut t = 0.0;
            let [a, c, d, e, g] = &mut b;
            fmi3::fmi3UpdateDiscreteStates(f.c, a, c, d, e, g, &mut t)
        }),
        ("fmi3EnterConfigurationMode", NEVER, false, |f| unsafe {
            fmi3::fmi3EnterConfigurationMode(f.c)
        }),
        ("fmi3GetClock", NEVER, false, |f| unsafe {
            fmi3::fmi3GetClock(f.c, ptr::null(), 0, ptr::null_mut())
        }),
    ]
}

#[test]
fn every_call_in_every_state_follows_the_fmi3_table() {
    for (name, allowed, succeeds, call) in cases() {
        for state in STATES {
            let fmu = in_state(state);
            let status = call(&fmu);
            let messages = fmu.messages();
            let illegal = messages
                .iter()
                .any(|m| m.starts_with(&format!("{name}: illegal call sequence")));
            if allowed.contains(&state) {
                assert!(!illegal, "{name} in {state:?} is legal: {messages:?}");
                let expected = if succeeds {
                    fmi3Status::OK
                } else {
                    fmi3Status::Error
                };
                assert_eq!(status, expected, "{name} in {state:?}: {messages:?}");
                if !succeeds {
                    assert!(
                        messages.iter().any(|m| m.starts_with(name)),
                        "{name} refused without naming it: {messages:?}"
                    );
                }
            } else {
                assert_eq!(
                    status,
                    fmi3Status::Error,
                    "{name} in {state:?} must be refused"
                );
                assert!(
                    illegal,
                    "{name} in {state:?}: no illegal-call message: {messages:?}"
                );
            }
        }
    }
}

#[test]
fn instantiation_refuses_event_mode_early_return_and_a_wrong_token() {
    let e = Fmu3::try_new(&token16(), true, false).err().unwrap();
    assert!(
        e.iter().any(|m| m.contains("eventModeUsed = true refused")),
        "{e:?}"
    );
    let e = Fmu3::try_new(&token16(), false, true).err().unwrap();
    assert!(
        e.iter()
            .any(|m| m.contains("earlyReturnAllowed = true refused")),
        "{e:?}"
    );
    let e = Fmu3::try_new("{not-the-token}", false, false)
        .err()
        .unwrap();
    assert!(
        e.iter().any(|m| m.starts_with(
            "fmi3InstantiateCoSimulation: instantiationToken {not-the-token} does not match"
        )),
        "{e:?}"
    );
    // The table for 3 vehicles is not the one of the default size (no config.txt here).
    assert!(Fmu3::try_new(VariableTable::new(3).unwrap().guid(), false, false).is_err());
    let _ = Fmu3::new;
}

#[test]
fn wrong_types_and_the_time_variable() {
    let f = in_state(S::Step);
    let table = VariableTable::new(16).unwrap();
    let valid = table.by_name("nbr[1].valid").unwrap().value_reference;
    let mut x = 0.0;
    // SAFETY: live instance, one value reference and one value.
    let s = unsafe { fmi3::fmi3GetFloat64(f.c, &valid, 1, &mut x, 1) };
    assert_eq!(s, fmi3Status::Error);
    let m = f.messages();
    assert!(
        m.iter().any(|m| m.starts_with("fmi3GetFloat64:")
            && m.contains("nbr[1].valid")
            && m.contains("fmi3GetBoolean")),
        "{m:?}"
    );
    let mut i = 0i8;
    // SAFETY: as above.
    let s = unsafe { fmi3::fmi3GetInt8(f.c, &valid, 1, &mut i, 1) };
    assert_eq!(s, fmi3Status::Error);
    let m = f.messages();
    assert!(
        m.iter()
            .any(|m| m.contains("no Int8 variables") && m.contains("nbr[1].valid")),
        "{m:?}"
    );
    // Two values for one reference: no arrays here.
    let mut two = [0.0; 2];
    let x_vr = table.by_name("x").unwrap().value_reference;
    // SAFETY: two writable values, one reference.
    let s = unsafe { fmi3::fmi3GetFloat64(f.c, &x_vr, 1, two.as_mut_ptr(), 2) };
    assert_eq!(s, fmi3Status::Error);
    assert!(f
        .messages()
        .iter()
        .any(|m| m.contains("scalar variables only")));
    // time reads the communication point.
    assert_eq!(do_step(&f, 0.0, 0.25), fmi3Status::OK);
    let time = fmi3::time_vr(&table);
    // SAFETY: one reference, one value.
    assert_eq!(
        unsafe { fmi3::fmi3GetFloat64(f.c, &time, 1, &mut x, 1) },
        fmi3Status::OK
    );
    assert_eq!(x, 0.25);
    // SAFETY: as above.
    assert_eq!(
        unsafe { fmi3::fmi3SetFloat64(f.c, &time, 1, &1.0, 1) },
        fmi3Status::Error
    );
}

#[test]
fn fmu_states_round_trip_through_serialization() {
    let f = in_state(S::Step);
    let table = VariableTable::new(16).unwrap();
    let x = table.by_name("nbr[1].x").unwrap().value_reference;
    let out = table.by_name("turn_rate_cmd").unwrap().value_reference;
    let set = |v: f64| unsafe { fmi3::fmi3SetFloat64(f.c, &x, 1, &v, 1) };
    let get = || {
        let mut y = f64::NAN;
        // SAFETY: one reference, one value.
        assert_eq!(
            unsafe { fmi3::fmi3GetFloat64(f.c, &out, 1, &mut y, 1) },
            fmi3Status::OK
        );
        y
    };
    assert_eq!(set(2.0), fmi3Status::OK);
    assert_eq!(do_step(&f, 0.0, 0.05), fmi3Status::OK);
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: live instance and a state of it throughout.
    unsafe {
        assert_eq!(fmi3::fmi3GetFMUState(f.c, &mut state), fmi3Status::OK);
        let mut size = 0;
        assert_eq!(
            fmi3::fmi3SerializedFMUStateSize(f.c, state, &mut size),
            fmi3Status::OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi3::fmi3SerializeFMUState(f.c, state, bytes.as_mut_ptr(), size),
            fmi3Status::OK
        );
        assert_eq!(set(3.0), fmi3Status::OK);
        assert_eq!(do_step(&f, 0.05, 0.05), fmi3Status::OK);
        let first = get();
        let mut copy: fmi3FMUState = ptr::null_mut();
        assert_eq!(
            fmi3::fmi3DeserializeFMUState(f.c, bytes.as_ptr(), size, &mut copy),
            fmi3Status::OK
        );
        assert_eq!(fmi3::fmi3SetFMUState(f.c, copy), fmi3Status::OK);
        assert_eq!(do_step(&f, 0.05, 0.05), fmi3Status::OK);
        assert_eq!(
            get().to_bits(),
            first.to_bits(),
            "the restored state steps the same"
        );
        // Damaged bytes are refused naming the call.
        bytes.truncate(size / 2);
        let mut bad: fmi3FMUState = ptr::null_mut();
        assert_eq!(
            fmi3::fmi3DeserializeFMUState(f.c, bytes.as_ptr(), bytes.len(), &mut bad),
            fmi3Status::Error
        );
        assert!(f
            .messages()
            .iter()
            .any(|m| m.starts_with("fmi3DeserializeFMUState: serialized state refused")));
        assert_eq!(fmi3::fmi3FreeFMUState(f.c, &mut state), fmi3Status::OK);
        assert_eq!(fmi3::fmi3FreeFMUState(f.c, &mut copy), fmi3Status::OK);
        assert!(state.is_null() && copy.is_null());
    }
}

#[test]
fn random_call_sequences_never_crash_and_refusals_name_the_call() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let cases = cases();
    for _ in 0..200 {
        let f = instance();
        let mut t = 0.0;
        for _ in 0..30 {
            let status = if rng.random_bool(0.3) {
                // A step at the right or a wrong time, or with a bad size.
                let h = [0.05, 0.0, -1.0, f64::NAN][rng.random_range(0..4)];
                let at = if rng.random_bool(0.8) { t } else { t + 1.0 };
                let s = do_step(&f, at, h);
                if s == fmi3Status::OK {
                    t = at + h;
                }
                s
            } else {
                let (name, _, _, call) = cases[rng.random_range(0..cases.len())];
                let s = call(&f);
                if name == "fmi3Reset" || name == "fmi3EnterInitializationMode" {
                    t = 0.0;
                }
                s
            };
            assert!(
                status == fmi3Status::OK || status == fmi3Status::Error,
                "{status:?}"
            );
            for m in f.messages() {
                if m.contains("illegal call sequence") {
                    assert!(m.starts_with("fmi3"), "{m}");
                }
            }
        }
    }
}
