//! 32 instances stepped from 8 threads give the same results as the same 32 stepped one after
//! the other, bit for bit. The threads also instantiate and free them.
//!
//! The 32 instances cover the 16 structural configurations (formation, observer on or off,
//! integrator, observer kind) twice, each in its own scripted scene. In the threaded run
//! every instance moves to another thread at every step (thread k steps the instances with
//! (i + n) mod 8 = k at step n, with a barrier between steps), so nothing may live in a
//! thread-local or a global; halfway, every instance round-trips its state through
//! fmi2GetFMUstate / fmi2SerializeFMUstate / fmi2DeSerializeFMUstate / fmi2SetFMUstate on
//! whichever thread holds it.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod robust_support;

use controller_fmu::fmi2;
use fmi::*;
use robust_support::{output_vrs, vr, Host};
use std::sync::{Barrier, Mutex};

const INSTANCES: usize = 32;
const THREADS: usize = 8;
const STEPS: usize = 400;
const H: f64 = 0.05;
const NEIGHBOURS: usize = 4;

/// VR of neighbour j's (0-based) field.
fn nbr(j: usize, field: &str) -> u32 {
    vr(&format!("nbr[{}].{field}", j + 1))
}

fn ok(host: &mut Host, what: &str, status: fmi2Status) {
    assert_eq!(status, fmi2Status::OK, "{what}: {:?}", host.log());
}

/// Instance i: its configuration, initialised at t = 0.
fn make(i: usize) -> Host {
    let mut host = Host::new(&format!("vehicle {i}"), false);
    let c = host.c;
    let config = i % 16;
    let integers = [
        1 + (config & 1) as i32,
        1 + ((config >> 1) & 1) as i32,
        1 + ((config >> 2) & 1) as i32,
    ];
    let observer = ((config >> 3) & 1) as i32;
    // Circular formations want K > 0.
    let k = if config & 1 == 1 { 0.5 } else { -1.0 };
    // SAFETY: a live instance; arrays of the lengths given.
    unsafe {
        let vrs = ["formation", "observer_integrator", "observer_kind"].map(vr);
        let s = fmi2::fmi2SetInteger(c, vrs.as_ptr(), 3, integers.as_ptr());
        ok(&mut host, "fmi2SetInteger", s);
        let s = fmi2::fmi2SetBoolean(c, &vr("use_observer"), 1, &observer);
        ok(&mut host, "fmi2SetBoolean", s);
        let s = fmi2::fmi2SetReal(c, &vr("K"), 1, &k);
        ok(&mut host, "fmi2SetReal", s);
        let s = fmi2::fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        ok(&mut host, "fmi2SetupExperiment", s);
        let s = fmi2::fmi2EnterInitializationMode(c);
        ok(&mut host, "fmi2EnterInitializationMode", s);
        let s = fmi2::fmi2ExitInitializationMode(c);
        ok(&mut host, "fmi2ExitInitializationMode", s);
    }
    host
}

/// Scene of instance i at step n: the own vehicle on a circle, the neighbours on lines.
fn inputs(i: usize, n: usize) -> (Vec<u32>, Vec<f64>) {
    let t = n as f64 * H;
    let (a, w) = (2.0 + i as f64 * 0.1, 0.2 + 0.01 * i as f64);
    let mut vrs = ["x", "y", "course", "speed", "turn_rate", "depth"]
        .map(vr)
        .to_vec();
    let mut values = vec![
        a * (w * t).sin(),
        a * (1.0 - (w * t).cos()),
        w * t,
        a * w,
        w,
        1.5 + 0.2 * (0.1 * t + i as f64).sin(),
    ];
    for j in 0..NEIGHBOURS {
        let (jf, fi) = (j as f64, i as f64);
        let course = 0.3 * jf - 0.1 * fi;
        vrs.extend([nbr(j, "x"), nbr(j, "y"), nbr(j, "course")]);
        values.extend([
            3.0 * jf - 4.0 + 0.8 * t * course.cos(),
            2.0 - jf + 0.01 * fi + 0.8 * t * course.sin(),
            course,
        ]);
    }
    (vrs, values)
}

/// One step of instance i at step n; its outputs afterwards. Halfway, first a round trip of
/// the whole state through its serialized form.
fn step(host: &mut Host, i: usize, n: usize) -> Vec<f64> {
    let c = host.c;
    let (vrs, values) = inputs(i, n);
    let valid: Vec<i32> = (0..NEIGHBOURS)
        .map(|j| !(n / 40 + j).is_multiple_of(5) as i32)
        .collect();
    let valid_vrs: Vec<u32> = (0..NEIGHBOURS).map(|j| nbr(j, "valid")).collect();
    let out_vrs = output_vrs();
    let mut out = vec![f64::NAN; out_vrs.len()];
    // SAFETY: a live instance, held by this thread alone; arrays of the lengths given;
    // pointers to locals; buffers of the sizes given.
    unsafe {
        if n == STEPS / 2 {
            round_trip(host);
        }
        let s = fmi2::fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr());
        ok(host, "fmi2SetReal", s);
        let s = fmi2::fmi2SetBoolean(c, valid_vrs.as_ptr(), NEIGHBOURS, valid.as_ptr());
        ok(host, "fmi2SetBoolean", s);
        let s = fmi2::fmi2DoStep(c, n as f64 * H, H, fmi2True);
        ok(host, "fmi2DoStep", s);
        let s = fmi2::fmi2GetReal(c, out_vrs.as_ptr(), out_vrs.len(), out.as_mut_ptr());
        ok(host, "fmi2GetReal", s);
    }
    out
}

/// # Safety
/// `host.c` is a live instance used by this thread alone.
unsafe fn round_trip(host: &mut Host) {
    let c = host.c;
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    let mut copy: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: by the caller's contract; pointers to locals; a buffer of `size` bytes.
    unsafe {
        let s = fmi2::fmi2GetFMUstate(c, &mut state);
        ok(host, "fmi2GetFMUstate", s);
        let s = fmi2::fmi2SerializedFMUstateSize(c, state, &mut size);
        ok(host, "fmi2SerializedFMUstateSize", s);
        let mut bytes = vec![0u8; size];
        let s = fmi2::fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr() as *mut _, size);
        ok(host, "fmi2SerializeFMUstate", s);
        let s = fmi2::fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const _, size, &mut copy);
        ok(host, "fmi2DeSerializeFMUstate", s);
        let s = fmi2::fmi2SetFMUstate(c, copy);
        ok(host, "fmi2SetFMUstate", s);
        let s = fmi2::fmi2FreeFMUstate(c, &mut state);
        ok(host, "fmi2FreeFMUstate", s);
        let s = fmi2::fmi2FreeFMUstate(c, &mut copy);
        ok(host, "fmi2FreeFMUstate", s);
    }
}

type Trace = Vec<Vec<f64>>;

fn serial() -> Vec<Trace> {
    (0..INSTANCES)
        .map(|i| {
            let mut host = make(i);
            (0..STEPS).map(|n| step(&mut host, i, n)).collect()
        })
        .collect()
}

/// Each instance is made, stepped and freed by the worker threads: thread k makes the
/// instances i with i mod 8 = k at step 0 (instantiations run in parallel), steps those with
/// (i + n) mod 8 = k at step n, and frees the ones it stepped last.
fn threaded() -> Vec<Trace> {
    let cells: Vec<Mutex<(Option<Host>, Trace)>> = (0..INSTANCES)
        .map(|_| Mutex::new((None, Vec::with_capacity(STEPS))))
        .collect();
    let barrier = Barrier::new(THREADS);
    std::thread::scope(|scope| {
        for k in 0..THREADS {
            let (cells, barrier) = (&cells, &barrier);
            scope.spawn(move || {
                for (i, cell) in cells.iter().enumerate() {
                    if i % THREADS == k {
                        cell.lock().unwrap().0 = Some(make(i));
                    }
                }
                barrier.wait();
                for n in 0..STEPS {
                    for (i, cell) in cells.iter().enumerate() {
                        if (i + n) % THREADS == k {
                            let mut guard = cell.lock().unwrap();
                            let (host, trace) = &mut *guard;
                            trace.push(step(host.as_mut().unwrap(), i, n));
                            if n == STEPS - 1 {
                                *host = None;
                            }
                        }
                    }
                    barrier.wait();
                }
            });
        }
    });
    cells
        .into_iter()
        .map(|cell| cell.into_inner().unwrap().1)
        .collect()
}

#[test]
fn threads_give_the_serial_results_bit_for_bit() {
    let serial = serial();
    let threaded = threaded();
    let bits = |traces: &[Trace]| -> Vec<Vec<Vec<u64>>> {
        traces
            .iter()
            .map(|t| {
                t.iter()
                    .map(|row| row.iter().map(|x| x.to_bits()).collect())
                    .collect()
            })
            .collect()
    };
    let (threaded_bits, serial_bits) = (bits(&threaded), bits(&serial));
    for i in 0..INSTANCES {
        for n in 0..STEPS {
            assert_eq!(
                threaded_bits[i][n], serial_bits[i][n],
                "instance {i}, step {n}: threaded {:?} serial {:?}",
                threaded[i][n], serial[i][n]
            );
        }
    }
    // The runs mean something: outputs move, every instance's trace is its own, and the
    // observer estimates (est_x of neighbour 1) are live.
    let mut distinct = serial_bits;
    distinct.sort();
    distinct.dedup();
    assert_eq!(
        distinct.len(),
        INSTANCES,
        "some instances gave identical traces"
    );
    for (i, trace) in serial.iter().enumerate() {
        let turn: Vec<f64> = trace.iter().map(|row| row[0]).collect();
        assert!(
            turn.iter().any(|&x| x != turn[0]),
            "instance {i}: turn_rate_cmd constant"
        );
        assert!(trace.iter().all(|row| row.iter().all(|x| x.is_finite())));
        assert!(
            trace[STEPS - 1][7] != 0.0,
            "instance {i}: no estimate of neighbour 1"
        );
    }
    println!(
        "{INSTANCES} instances x {STEPS} steps on {THREADS} threads: all {} outputs equal the serial run",
        INSTANCES * STEPS * serial[0][0].len()
    );
}
