//! Executes the fuzzer's [`Op`]s on an instance through the exported functions, asks the
//! model what each call must do, and checks the FMU did exactly that: the status (fmi2OK or
//! fmi2Error, never fmi2Discard), the log (a line naming the call for every error, the
//! illegal-sequence line exactly when the standard's table forbids the call), the values
//! read back (bit for bit), and the FMU-state handles.
#![allow(dead_code)]
mod resolve;

use crate::robust_actions::{Nulls, Op, TimeArg};
use crate::robust_model::{self as model, BlobPool, Call, Expect, Model, Stats, Ty, Val};
use crate::robust_support::{Host, LogLine};
use controller_fmu::fmi2;
use fmi::*;
pub use resolve::*;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

/// One instance of a run with its model.
pub struct Slot {
    pub host: Host,
    pub model: Model,
}

/// What the calls of one sequence share.
pub struct Shared {
    /// Serialized states of this run (all of the default FMU, so any instance reads them).
    pub pool: BlobPool,
    /// FMU states freed earlier (possibly reused addresses since).
    pub stale: Vec<usize>,
    /// A buffer that is no FMU state, passed as one.
    pub garbage: Box<[u64; 32]>,
    pub stats: Stats,
}

impl Shared {
    pub fn new() -> Self {
        Shared {
            pool: Vec::new(),
            stale: Vec::new(),
            garbage: Box::new([0xABAB_ABAB_ABAB_ABAB; 32]),
            stats: Stats::default(),
        }
    }
}

/// Check one call's status and log against the expectation.
pub fn check(
    call_name: &str,
    status: fmi2Status,
    expect: Expect,
    log: &[LogLine],
    events_allowed: bool,
    stats: &mut Stats,
) {
    stats.calls += 1;
    *stats.per_call.entry(leak(call_name)).or_default() += 1;
    let context = || format!("{call_name}: expected {expect:?}, got {status:?}; log {log:?}");
    assert!(
        [fmi2Status::OK, fmi2Status::Warning, fmi2Status::Error].contains(&status),
        "only fmi2OK, fmi2Warning and fmi2Error are expected, never fmi2Discard: {}",
        context()
    );
    for line in log {
        assert!(line.format_ok, "logger not called with \"%s\": {line:?}");
        assert!(
            !line.message.contains("internal error"),
            "internal error: {}",
            context()
        );
        if line.status == fmi2Status::Error.0 {
            assert_eq!(line.category, "logStatusError", "{line:?}");
        }
        if line.status == fmi2Status::Warning.0 {
            assert_eq!(line.category, "logStatusWarning", "{line:?}");
        }
        if line.status == fmi2Status::OK.0 {
            assert!(
                events_allowed,
                "event logged with debug logging off: {}",
                context()
            );
        }
    }
    let illegal_line = format!("{call_name}: illegal call sequence");
    let error_lines: Vec<&LogLine> = log
        .iter()
        .filter(|l| l.status != fmi2Status::OK.0)
        .collect();
    match expect {
        Expect::Ok => {
            assert_eq!(status, fmi2Status::OK, "{}", context());
            assert!(error_lines.is_empty(), "{}", context());
            stats.ok += 1;
        }
        Expect::Warning => {
            assert_eq!(status, fmi2Status::Warning, "{}", context());
            assert!(
                error_lines
                    .iter()
                    .any(|l| l.status == 1 && l.message.starts_with(call_name)),
                "{}",
                context()
            );
            assert!(error_lines.iter().all(|l| l.status == 1), "{}", context());
            stats.warnings += 1;
        }
        Expect::Illegal => {
            assert_eq!(status, fmi2Status::Error, "{}", context());
            assert!(
                error_lines
                    .iter()
                    .any(|l| l.status == 3 && l.message.starts_with(&illegal_line)),
                "{}",
                context()
            );
            stats.illegal += 1;
        }
        Expect::Refused => {
            assert_eq!(status, fmi2Status::Error, "{}", context());
            assert!(
                error_lines.iter().any(|l| l.status == 3
                    && l.message.starts_with(&format!("{call_name}: "))
                    && !l.message.starts_with(&illegal_line)),
                "{}",
                context()
            );
            stats.refused += 1;
        }
    }
}

fn leak(name: &str) -> &'static str {
    Box::leak(name.to_string().into_boxed_str())
}

impl Slot {
    fn finish(&mut self, call: Call, status: fmi2Status, expect: Expect, stats: &mut Stats) {
        let log = self.host.log();
        let events = self.model.debug_logging && self.model.events;
        check(call.name(), status, expect, &log, events, stats);
    }
}

/// Run `op` on `slot` (the other instance of the run is `other`), checking everything.
pub fn exec(slot: &mut Slot, other: &Model, op: &Op, shared: &mut Shared) {
    let c = slot.host.c;
    let s = &mut shared.stats;
    match op {
        Op::SetDebugLogging(on, categories, null_array) => {
            const NAMES: [&str; 4] = ["logEvents", "logStatusWarning", "logStatusError", "x%s"];
            let names: Vec<Option<&str>> =
                categories.iter().map(|&i| NAMES.get(i).copied()).collect();
            let owned: Vec<Option<CString>> = names
                .iter()
                .map(|n| n.map(|n| CString::new(n).unwrap()))
                .collect();
            let pointers: Vec<*const c_char> = owned
                .iter()
                .map(|c| c.as_ref().map_or(null(), |c| c.as_ptr()))
                .collect();
            let array = if *null_array {
                null()
            } else {
                pointers.as_ptr()
            };
            // SAFETY: NULL or an array of pointers.len() NULL or NUL-terminated strings.
            let status =
                unsafe { fmi2::fmi2SetDebugLogging(c, *on as fmi2Boolean, pointers.len(), array) };
            let null_entry = names.iter().any(Option::is_none);
            let expect = if (*null_array || null_entry) && !names.is_empty() {
                Expect::Refused
            } else {
                let names: Vec<&str> = names.into_iter().flatten().collect();
                slot.model.set_debug_logging(*on, &names)
            };
            slot.finish(Call::SetDebugLogging, status, expect, s);
        }
        Op::Setup(start, stop) => {
            let (start, stop) = (start.value(), stop.map(|x| x.value()));
            // SAFETY: a live instance.
            let status = unsafe {
                fmi2::fmi2SetupExperiment(
                    c,
                    fmi2True,
                    -1.0,
                    start,
                    stop.is_some() as fmi2Boolean,
                    stop.unwrap_or(f64::NAN),
                )
            };
            let expect = slot.model.setup(start, stop);
            slot.finish(Call::SetupExperiment, status, expect, s);
        }
        Op::EnterInit | Op::ExitInit | Op::Terminate | Op::Reset => {
            let (call, f): (Call, unsafe extern "C" fn(fmi2Component) -> fmi2Status) = match op {
                Op::EnterInit => (Call::EnterInit, fmi2::fmi2EnterInitializationMode),
                Op::ExitInit => (Call::ExitInit, fmi2::fmi2ExitInitializationMode),
                Op::Terminate => (Call::Terminate, fmi2::fmi2Terminate),
                _ => (Call::Reset, fmi2::fmi2Reset),
            };
            // SAFETY: a live instance.
            let status = unsafe { f(c) };
            let expect = slot.model.transition(call);
            slot.finish(call, status, expect, s);
        }
        Op::GetReal(vrs, nulls) => get_values(slot, Ty::Real, vrs, *nulls, s),
        Op::GetInteger(vrs, nulls) => get_values(slot, Ty::Integer, vrs, *nulls, s),
        Op::GetBoolean(vrs, nulls) => get_values(slot, Ty::Boolean, vrs, *nulls, s),
        Op::GetString(vrs, nulls) | Op::SetString(vrs, nulls) => {
            let refs: Vec<u32> = vrs.iter().map(|v| v.resolve()).collect();
            let mut strings: Vec<fmi2String> = vec![c"text".as_ptr(); refs.len()];
            let (vr_ptr, value_ptr) = (
                arrays(&refs, *nulls, true),
                arrays(&strings, *nulls, false) as *mut fmi2String,
            );
            let (call, status) = if matches!(op, Op::GetString(..)) {
                let out = if value_ptr.is_null() {
                    null_mut()
                } else {
                    strings.as_mut_ptr()
                };
                // SAFETY: NULL or arrays of refs.len() elements.
                (Call::GetString, unsafe {
                    fmi2::fmi2GetString(c, vr_ptr, refs.len(), out)
                })
            } else {
                // SAFETY: as above.
                (Call::SetString, unsafe {
                    fmi2::fmi2SetString(c, vr_ptr, refs.len(), value_ptr)
                })
            };
            // No String variables: only the empty call succeeds.
            let expect = match slot.model.gate(call) {
                Err(e) => e,
                Ok(()) if refs.is_empty() => Expect::Ok,
                Ok(()) => Expect::Refused,
            };
            slot.finish(call, status, expect, s);
        }
        Op::SetReal(items, nulls) => {
            let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
            let values: Vec<f64> = items.iter().map(|(_, x)| x.value()).collect();
            // SAFETY: NULL or arrays of refs.len() elements.
            let status = unsafe {
                fmi2::fmi2SetReal(
                    c,
                    arrays(&refs, *nulls, true),
                    refs.len(),
                    arrays(&values, *nulls, false),
                )
            };
            let model_items: Vec<(u32, Val)> = refs
                .iter()
                .zip(&values)
                .map(|(&r, &x)| (r, Val::Real(x)))
                .collect();
            set_expect(slot, Call::SetReal, status, &model_items, *nulls, s);
        }
        Op::SetInteger(items, nulls) | Op::SetBoolean(items, nulls) => {
            let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
            let values: Vec<i32> = items.iter().map(|(_, x)| *x).collect();
            let (vr_ptr, value_ptr) = (arrays(&refs, *nulls, true), arrays(&values, *nulls, false));
            let integer = matches!(op, Op::SetInteger(..));
            // SAFETY: NULL or arrays of refs.len() elements.
            let status = unsafe {
                if integer {
                    fmi2::fmi2SetInteger(c, vr_ptr, refs.len(), value_ptr)
                } else {
                    fmi2::fmi2SetBoolean(c, vr_ptr, refs.len(), value_ptr)
                }
            };
            let model_items: Vec<(u32, Val)> = refs
                .iter()
                .zip(&values)
                .map(|(&r, &x)| {
                    (
                        r,
                        if integer {
                            Val::Integer(x)
                        } else {
                            Val::Boolean(x != 0)
                        },
                    )
                })
                .collect();
            let call = if integer {
                Call::SetInteger
            } else {
                Call::SetBoolean
            };
            set_expect(slot, call, status, &model_items, *nulls, s);
        }
        Op::DoStep(t, h, no_set_prior) => {
            let now = slot.model.s.time;
            let t = match t {
                TimeArg::Current => now,
                TimeArg::NearlyCurrent => now + 0.5e-9 * now.abs().max(1.0),
                TimeArg::Offset(d) => now + d,
                TimeArg::Absolute(x) => x.value(),
            };
            let h = h.value();
            // SAFETY: a live instance.
            let status = unsafe { fmi2::fmi2DoStep(c, t, h, *no_set_prior as fmi2Boolean) };
            let expect = slot.model.do_step(t, h);
            slot.finish(Call::DoStep, status, expect, s);
            if matches!(expect, Expect::Ok | Expect::Warning) {
                s.steps_ok += 1;
                compare_outputs(slot, s);
            } else if slot.model.s.st == model::St::Error && status == fmi2Status::Error {
                s.steps_diverged += 1;
            }
        }
        _ => crate::robust_exec_states::exec_states(slot, other, op, shared),
    }
}

fn set_expect(
    slot: &mut Slot,
    call: Call,
    status: fmi2Status,
    items: &[(u32, Val)],
    nulls: Nulls,
    s: &mut Stats,
) {
    let expect = match slot.model.gate(call) {
        Err(e) => e,
        Ok(()) if any_null(nulls, items.len()) => Expect::Refused,
        Ok(()) => slot.model.set(call, items),
    };
    slot.finish(call, status, expect, s);
}

/// fmi2GetReal/Integer/Boolean, with the values compared bit for bit.
fn get_values(
    slot: &mut Slot,
    ty: Ty,
    vrs: &[crate::robust_actions::VrArg],
    nulls: Nulls,
    s: &mut Stats,
) {
    let refs: Vec<u32> = vrs.iter().map(|v| v.resolve()).collect();
    let n = refs.len();
    let c = slot.host.c;
    let mut reals = vec![-7.5f64; n];
    let mut ints = vec![-99i32; n];
    let vr_ptr = arrays(&refs, nulls, true);
    let null_out = arrays(&refs, nulls, false).is_null();
    // SAFETY: NULL or arrays of n elements.
    let (call, status) = unsafe {
        match ty {
            Ty::Real => {
                let out = if null_out {
                    null_mut()
                } else {
                    reals.as_mut_ptr()
                };
                (Call::GetReal, fmi2::fmi2GetReal(c, vr_ptr, n, out))
            }
            Ty::Integer => {
                let out = if null_out {
                    null_mut()
                } else {
                    ints.as_mut_ptr()
                };
                (Call::GetInteger, fmi2::fmi2GetInteger(c, vr_ptr, n, out))
            }
            Ty::Boolean => {
                let out = if null_out {
                    null_mut()
                } else {
                    ints.as_mut_ptr()
                };
                (Call::GetBoolean, fmi2::fmi2GetBoolean(c, vr_ptr, n, out))
            }
        }
    };
    let expected = match slot.model.gate(call) {
        Err(e) => Err(e),
        Ok(()) if any_null(nulls, n) => Err(Expect::Refused),
        Ok(()) => slot.model.get(call, &refs, ty),
    };
    let expect = expected.as_ref().err().copied().unwrap_or(Expect::Ok);
    slot.finish(call, status, expect, s);
    if let Ok(values) = expected {
        for (k, value) in values.iter().enumerate() {
            let same = match *value {
                Val::Real(x) => reals[k].to_bits() == x.to_bits(),
                Val::Integer(i) => ints[k] == i,
                Val::Boolean(b) => ints[k] == b as i32,
            };
            assert!(
                same,
                "{} of vr {} ({:?}): FMU gave {} / {}, model {value:?}",
                call.name(),
                refs[k],
                model::var(refs[k]).map(model::name),
                reals[k],
                ints[k]
            );
        }
    }
}

/// After a successful fmi2DoStep: every output equals the reference Controller's, bit for bit.
pub fn compare_outputs(slot: &mut Slot, s: &mut Stats) {
    let vrs = model::output_vrs();
    let mut out = vec![f64::NAN; vrs.len()];
    // SAFETY: arrays of vrs.len() elements.
    let status =
        unsafe { fmi2::fmi2GetReal(slot.host.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
    slot.finish(Call::GetReal, status, Expect::Ok, s);
    let expected = model::flatten(slot.model.s.outputs.as_ref().expect("outputs after a step"));
    for (k, (&got, &want)) in out.iter().zip(&expected).enumerate() {
        assert!(
            got.to_bits() == want.to_bits(),
            "after fmi2DoStep at t = {}: output {} is {got}, the plain Controller gives {want}",
            slot.model.s.time,
            model::name(model::var(vrs[k]).unwrap())
        );
    }
    s.outputs_compared += 1;
}
