//! Life cycles of the FMU in one process, for a leak checker (scripts/leakcheck.sh runs this
//! under valgrind; tests/robust_leaks.rs runs the short form).
//!
//! ```sh
//! robust_cycles [--cycles N] [--no-logger] [--leak-one]
//! ```
//!
//! Phase 1, N times: fmi2Instantiate (debug logging on), fmi2SetupExperiment, parameters,
//! fmi2EnterInitializationMode, fmi2ExitInitializationMode, inputs and 5 fmi2DoStep, one
//! refused and one illegal call (their log lines), an FMU state left for fmi2FreeInstance to
//! free, fmi2Terminate, fmi2FreeInstance; and a refused fmi2Instantiate (wrong GUID).
//! Phase 2, N times on one stepping instance: fmi2GetFMUstate, fmi2SerializedFMUstateSize,
//! fmi2SerializeFMUstate, fmi2DeSerializeFMUstate, fmi2SetFMUstate, a refused
//! deserialization of damaged bytes, fmi2FreeFMUstate of both states, one fmi2DoStep.
//!
//! Phase 3, N times: the FMI 3.0 life of an instance (fmi3InstantiateCoSimulation, inputs,
//! fmi3EnterInitializationMode, fmi3ExitInitializationMode, 5 fmi3DoStep, one illegal call,
//! fmi3GetFMUState, fmi3SerializeFMUState, fmi3DeserializeFMUState, fmi3SetFMUState, one more
//! step, one state left for fmi3FreeInstance, fmi3Terminate, fmi3FreeInstance), with a Rust
//! fmi3LogMessageCallback counting the messages (FMI 3.0's logger is not variadic).
//!
//! The FMU logs through a real variadic C logger: a shim compiled with the system C compiler
//! (`cc`) at start and loaded with dlopen, which formats every message with vsnprintf and
//! counts the messages. `--no-logger` passes no logger instead. `--leak-one` leaks one
//! allocation on purpose, to show the leak checker catches one.
// A test driver, as the tests are: a failed unwrap is a failed check.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use anyhow::{anyhow, bail, Context as _};
use controller_fmu::fmi2::{self, VariableTable};
use fmi::*;
use std::ffi::{c_char, c_int, c_void, CString};
use std::process::{Command, ExitCode};

const SHIM_C: &str = r#"
#include <stdarg.h>
#include <stdio.h>
typedef struct { unsigned long messages; unsigned long bytes; } counter_t;
void cycles_logger(void *env, const char *instance, int status, const char *category,
                   const char *format, ...) {
    char text[4096];
    va_list ap;
    va_start(ap, format);
    int n = vsnprintf(text, sizeof text, format, ap);
    va_end(ap);
    counter_t *c = (counter_t *)env;
    if (c) { c->messages++; c->bytes += n > 0 ? (unsigned long)n : 0; }
    (void)instance; (void)status; (void)category;
}
"#;

/// What the shim counts (its counter_t).
#[repr(C)]
#[derive(Default)]
struct Counter {
    messages: std::ffi::c_ulong,
    bytes: std::ffi::c_ulong,
}

extern "C" {
    fn dlopen(filename: *const c_char, flags: c_int) -> *mut c_void;
    fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
}
const RTLD_NOW: c_int = 2;

type Logger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// Compile and load the logger shim.
fn load_logger() -> anyhow::Result<Logger> {
    let dir = std::env::temp_dir();
    let source = dir.join(format!("robust_cycles_shim_{}.c", std::process::id()));
    let library = dir.join(format!("robust_cycles_shim_{}.so", std::process::id()));
    std::fs::write(&source, SHIM_C).with_context(|| source.display().to_string())?;
    let status = Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&library)
        .arg(&source)
        .status()
        .context("the logger shim needs a C compiler `cc`")?;
    let _ = std::fs::remove_file(&source);
    if !status.success() {
        bail!("cc failed on the logger shim");
    }
    let path = CString::new(library.to_str().context("temp dir is not UTF-8")?)?;
    // SAFETY: dlopen of our own shim (no initialisers) with a NUL-terminated path.
    let handle = unsafe { dlopen(path.as_ptr(), RTLD_NOW) };
    let _ = std::fs::remove_file(&library);
    if handle.is_null() {
        bail!("dlopen {} failed", library.display());
    }
    // SAFETY: a live handle and a NUL-terminated symbol name.
    let symbol = unsafe { dlsym(handle, c"cycles_logger".as_ptr()) };
    if symbol.is_null() {
        bail!("cycles_logger not found in the shim");
    }
    // SAFETY: the symbol is the shim's function, which has the fmi2CallbackLogger signature.
    Ok(unsafe { std::mem::transmute::<*mut c_void, Logger>(symbol) })
}

struct Options {
    cycles: usize,
    logger: bool,
    leak_one: bool,
}

fn options() -> anyhow::Result<Options> {
    let mut o = Options {
        cycles: 1000,
        logger: true,
        leak_one: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--cycles" => {
                let n = args.next().context("--cycles needs a number")?;
                o.cycles = n
                    .parse()
                    .map_err(|_| anyhow!("--cycles {n}: not a whole number"))?;
            }
            "--no-logger" => o.logger = false,
            "--leak-one" => o.leak_one = true,
            other => {
                bail!(
                    "unknown argument {other} (usage: robust_cycles [--cycles N] [--no-logger] [--leak-one])"
                )
            }
        }
    }
    Ok(o)
}

/// Checks a status; the cycles stop at the first surprise.
fn expect(what: &str, got: fmi2Status, want: fmi2Status) -> anyhow::Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(anyhow!("{what}: {got:?}, expected {want:?}"))
    }
}

/// Value references by name.
struct Refs {
    inputs: [u32; 7],
    valid: [u32; 2],
    outputs: Vec<u32>,
    nan_target: u32,
    use_observer: u32,
    observer_kind: u32,
}

impl Refs {
    fn new(table: &VariableTable) -> Self {
        let vr = |name: &str| {
            table
                .by_name(name)
                .unwrap_or_else(|| panic!("no variable {name}"))
                .value_reference
        };
        let outputs = [
            "turn_rate_cmd",
            "steer_cmd",
            "elevator_cmd",
            "thrust_cmd",
            "order_estimate",
            "K_effective",
        ];
        Refs {
            inputs: [
                "x", "y", "course", "nbr[1].x", "nbr[1].y", "nbr[2].x", "nbr[2].y",
            ]
            .map(vr),
            valid: ["nbr[1].valid", "nbr[2].valid"].map(vr),
            outputs: outputs.into_iter().map(vr).collect(),
            nan_target: vr("x"),
            use_observer: vr("use_observer"),
            observer_kind: vr("observer_kind"),
        }
    }
}

struct Run {
    refs: Refs,
    callbacks: fmi2CallbackFunctions,
    guid: CString,
    calls: u64,
    /// Sum of all outputs read, printed so that nothing is optimised away.
    checksum: f64,
}

const H: f64 = 0.05;

impl Run {
    fn instantiate(&mut self, name: &str, guid: &CString) -> fmi2Component {
        let name = CString::new(name).unwrap();
        self.calls += 1;
        // SAFETY: valid strings; the callbacks struct and the counter it points to outlive
        // every instance (both live in `main`'s frame).
        unsafe {
            fmi2::fmi2Instantiate(
                name.as_ptr(),
                fmi2Type::CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &self.callbacks,
                fmi2False,
                fmi2True,
            )
        }
    }

    /// Set inputs for step n and do it; read the outputs.
    ///
    /// # Safety
    /// `c` is a live instance in stepComplete.
    unsafe fn step(&mut self, c: fmi2Component, n: usize) -> anyhow::Result<()> {
        let t = n as f64 * H;
        let r = &self.refs;
        let (vrs, valid_vrs, outputs) = (r.inputs, r.valid, &r.outputs);
        let values = [t, 0.2 * t, 0.1, 3.0 + t, -1.0, -2.0, 4.0 - 0.5 * t];
        let valid = [1i32, 1];
        let mut out = vec![0.0f64; outputs.len()];
        // SAFETY: the caller's live instance; arrays of the lengths given.
        unsafe {
            expect(
                "fmi2SetReal",
                fmi2::fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr()),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2SetBoolean",
                fmi2::fmi2SetBoolean(c, valid_vrs.as_ptr(), 2, valid.as_ptr()),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2DoStep",
                fmi2::fmi2DoStep(c, t, H, fmi2True),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2GetReal",
                fmi2::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()),
                fmi2Status::OK,
            )?;
        }
        self.calls += 4;
        self.checksum += out.iter().sum::<f64>();
        Ok(())
    }

    /// Phase 1: one whole life of an instance.
    fn life_cycle(&mut self, k: usize) -> anyhow::Result<()> {
        let guid = self.guid.clone();
        let c = self.instantiate(&format!("cycle {k}"), &guid);
        if c.is_null() {
            bail!("fmi2Instantiate returned NULL");
        }
        // SAFETY: `c` is live until fmi2FreeInstance at the end; arrays as given.
        unsafe {
            expect(
                "fmi2SetupExperiment",
                fmi2::fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2SetBoolean(use_observer)",
                fmi2::fmi2SetBoolean(c, &self.refs.use_observer, 1, &1),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2SetInteger(observer_kind)",
                fmi2::fmi2SetInteger(c, &self.refs.observer_kind, 1, &(1 + (k % 3) as i32)),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2EnterInitializationMode",
                fmi2::fmi2EnterInitializationMode(c),
                fmi2Status::OK,
            )?;
            expect(
                "fmi2ExitInitializationMode",
                fmi2::fmi2ExitInitializationMode(c),
                fmi2Status::OK,
            )?;
            self.calls += 5;
            for n in 0..5 {
                self.step(c, n)?;
            }
            // A refused value and an illegal call: both log an error.
            expect(
                "fmi2SetReal(NaN)",
                fmi2::fmi2SetReal(c, &self.refs.nan_target, 1, &f64::NAN),
                fmi2Status::Error,
            )?;
            expect(
                "fmi2EnterInitializationMode (illegal)",
                fmi2::fmi2EnterInitializationMode(c),
                fmi2Status::Error,
            )?;
            // A state the importer never frees: fmi2FreeInstance must.
            let mut state: fmi2FMUstate = std::ptr::null_mut();
            expect(
                "fmi2GetFMUstate",
                fmi2::fmi2GetFMUstate(c, &mut state),
                fmi2Status::OK,
            )?;
            expect("fmi2Terminate", fmi2::fmi2Terminate(c), fmi2Status::OK)?;
            fmi2::fmi2FreeInstance(c);
            self.calls += 5;
        }
        // A refused instantiation.
        let wrong = CString::new("{not-the-guid}").unwrap();
        if !self.instantiate("refused", &wrong).is_null() {
            bail!("fmi2Instantiate accepted a wrong GUID");
        }
        Ok(())
    }

    /// Phase 2: FMU-state round trips on one instance.
    fn state_cycles(&mut self, cycles: usize) -> anyhow::Result<()> {
        let guid = self.guid.clone();
        let c = self.instantiate("states", &guid);
        if c.is_null() {
            bail!("fmi2Instantiate returned NULL");
        }
        // SAFETY: `c` is live until fmi2FreeInstance at the end; pointers to locals; buffers
        // of the sizes given.
        unsafe {
            fmi2::fmi2SetBoolean(c, &self.refs.use_observer, 1, &1);
            fmi2::fmi2EnterInitializationMode(c);
            expect(
                "fmi2ExitInitializationMode",
                fmi2::fmi2ExitInitializationMode(c),
                fmi2Status::OK,
            )?;
            for k in 0..cycles {
                let mut state: fmi2FMUstate = std::ptr::null_mut();
                expect(
                    "fmi2GetFMUstate",
                    fmi2::fmi2GetFMUstate(c, &mut state),
                    fmi2Status::OK,
                )?;
                let mut size = 0usize;
                expect(
                    "fmi2SerializedFMUstateSize",
                    fmi2::fmi2SerializedFMUstateSize(c, state, &mut size),
                    fmi2Status::OK,
                )?;
                let mut bytes = vec![0u8; size];
                expect(
                    "fmi2SerializeFMUstate",
                    fmi2::fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr() as *mut _, size),
                    fmi2Status::OK,
                )?;
                let mut copy: fmi2FMUstate = std::ptr::null_mut();
                expect(
                    "fmi2DeSerializeFMUstate",
                    fmi2::fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const _, size, &mut copy),
                    fmi2Status::OK,
                )?;
                expect(
                    "fmi2SetFMUstate",
                    fmi2::fmi2SetFMUstate(c, copy),
                    fmi2Status::OK,
                )?;
                bytes[size / 2] ^= 1;
                let mut refused: fmi2FMUstate = std::ptr::null_mut();
                expect(
                    "fmi2DeSerializeFMUstate (damaged)",
                    fmi2::fmi2DeSerializeFMUstate(
                        c,
                        bytes.as_ptr() as *const _,
                        size,
                        &mut refused,
                    ),
                    fmi2Status::Error,
                )?;
                expect(
                    "fmi2FreeFMUstate",
                    fmi2::fmi2FreeFMUstate(c, &mut state),
                    fmi2Status::OK,
                )?;
                expect(
                    "fmi2FreeFMUstate",
                    fmi2::fmi2FreeFMUstate(c, &mut copy),
                    fmi2Status::OK,
                )?;
                self.calls += 8;
                self.step(c, k)?;
            }
            fmi2::fmi2FreeInstance(c);
            self.calls += 4;
        }
        Ok(())
    }
}

/// The fmi3LogMessageCallback of phase 3: counts into the [`Counter`] behind `env`.
unsafe extern "C" fn count_message(
    env: fmi::fmi3::fmi3InstanceEnvironment,
    _status: fmi::fmi3::fmi3Status,
    _category: fmi::fmi3::fmi3String,
    message: fmi::fmi3::fmi3String,
) {
    // SAFETY: env is the Counter main passed; message is NUL-terminated.
    unsafe {
        let c = &mut *(env as *mut Counter);
        c.messages += 1;
        c.bytes += std::ffi::CStr::from_ptr(message).to_bytes().len() as std::ffi::c_ulong;
    }
}

/// Phase 3: one FMI 3.0 life of an instance, FMU-state round trip included.
fn fmi3_life(run: &mut Run, counter: &mut Counter, logger: bool) -> anyhow::Result<()> {
    use controller_fmu::fmi3 as f3;
    use fmi::fmi3::*;
    let ok = |what: &str, got: fmi3Status| expect(what, fmi2Status(got.0), fmi2Status::OK);
    let name = c"fmi3 cycle";
    // SAFETY (all calls below): a live instance from fmi3InstantiateCoSimulation, arrays of
    // the lengths passed, out-pointers to locals; the counter outlives the instance.
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            run.guid.as_ptr(),
            std::ptr::null(),
            fmi3False,
            fmi3True,
            fmi3False,
            fmi3False,
            std::ptr::null(),
            0,
            counter as *mut Counter as *mut c_void,
            if logger { Some(count_message) } else { None },
            None,
        );
        if c.is_null() {
            bail!("fmi3InstantiateCoSimulation returned NULL");
        }
        let inputs = [1.0, 2.0, 0.3, 4.0, -1.0, -3.0, 2.5];
        let n = inputs.len();
        ok(
            "fmi3SetFloat64",
            f3::fmi3SetFloat64(c, run.refs.inputs.as_ptr(), n, inputs.as_ptr(), n),
        )?;
        ok(
            "fmi3EnterInitializationMode",
            f3::fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, 1.0),
        )?;
        ok(
            "fmi3ExitInitializationMode",
            f3::fmi3ExitInitializationMode(c),
        )?;
        let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
        let mut step = |k: usize| {
            f3::fmi3DoStep(
                c,
                k as f64 * 0.05,
                0.05,
                fmi3True,
                &mut a,
                &mut b,
                &mut e,
                &mut last,
            )
        };
        for k in 0..5 {
            ok("fmi3DoStep", step(k))?;
        }
        // Illegal here: refused with a log line, no effect.
        expect(
            "fmi3EnterInitializationMode in Step Mode",
            fmi2Status(f3::fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0).0),
            fmi2Status::Error,
        )?;
        let mut state: fmi3FMUState = std::ptr::null_mut();
        ok("fmi3GetFMUState", f3::fmi3GetFMUState(c, &mut state))?;
        let mut size = 0;
        ok(
            "fmi3SerializedFMUStateSize",
            f3::fmi3SerializedFMUStateSize(c, state, &mut size),
        )?;
        let mut bytes = vec![0u8; size];
        ok(
            "fmi3SerializeFMUState",
            f3::fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size),
        )?;
        let mut copy: fmi3FMUState = std::ptr::null_mut();
        ok(
            "fmi3DeserializeFMUState",
            f3::fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut copy),
        )?;
        ok("fmi3SetFMUState", f3::fmi3SetFMUState(c, copy))?;
        ok("fmi3FreeFMUState", f3::fmi3FreeFMUState(c, &mut copy))?;
        ok("fmi3DoStep", step(5))?;
        let mut out = vec![0.0; run.refs.outputs.len()];
        let m = out.len();
        ok(
            "fmi3GetFloat64",
            f3::fmi3GetFloat64(c, run.refs.outputs.as_ptr(), m, out.as_mut_ptr(), m),
        )?;
        run.checksum += out.iter().sum::<f64>();
        run.calls += 16;
        // `state` is left for fmi3FreeInstance to free.
        ok("fmi3Terminate", f3::fmi3Terminate(c))?;
        f3::fmi3FreeInstance(c);
    }
    Ok(())
}

/// Lose 1000 bytes for good (before the cycles, which overwrite any stale copy of the
/// pointer on the stack, so that valgrind classifies them as definitely lost).
#[inline(never)]
fn leak_one() {
    let bytes = std::hint::black_box(vec![0x5au8; 1000]);
    std::mem::forget(bytes);
}

fn main() -> ExitCode {
    let options = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("robust_cycles: {e:#}");
            return ExitCode::from(2);
        }
    };
    let logger = if options.logger {
        match load_logger() {
            Ok(l) => Some(l),
            Err(e) => {
                eprintln!("robust_cycles: {e:#}");
                return ExitCode::from(2);
            }
        }
    } else {
        None
    };
    if options.leak_one {
        leak_one();
    }
    let mut counter = Counter::default();
    let table = VariableTable::new(16).expect("the default table");
    let mut run = Run {
        callbacks: fmi2CallbackFunctions {
            logger,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &mut counter as *mut Counter as *mut c_void,
        },
        guid: CString::new(table.guid()).unwrap(),
        refs: Refs::new(&table),
        calls: 0,
        checksum: 0.0,
    };
    let mut counter3 = Counter::default();
    let outcome = (0..options.cycles)
        .try_for_each(|k| run.life_cycle(k))
        .and_then(|()| run.state_cycles(options.cycles))
        .and_then(|()| {
            (0..options.cycles).try_for_each(|_| fmi3_life(&mut run, &mut counter3, options.logger))
        });
    if let Err(e) = outcome {
        eprintln!("robust_cycles: {e:#}");
        return ExitCode::FAILURE;
    }
    println!(
        "robust_cycles: {n} instance life cycles, {n} FMU-state cycles and {n} FMI 3.0 life \
         cycles, {} calls, {} log messages ({} bytes), output checksum {}",
        run.calls,
        counter.messages + counter3.messages,
        counter.bytes + counter3.bytes,
        run.checksum,
        n = options.cycles
    );
    ExitCode::SUCCESS
}
