//! String variables through the frame, in both FMI versions: a small model with a String
//! parameter, a String input and a String output computed at each step (and a Real, for
//! comparison), exported by `export_fmi2!` and `export_fmi3!` into this test binary and
//! called in-process. Checked: the XML of both versions, get and set (refusals named), the
//! text in FMU states and their serialized bytes, and that getting values allocates nothing
//! (a counting global allocator).
#![allow(non_snake_case, clippy::unwrap_used, clippy::expect_used)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::ptr;
use std::sync::Mutex;

use fmi::fmi3::*;
use fmi::*;
use fmi_export::bytes::put_str;
use fmi_export::fmi2::Description;
use fmi_export::{
    Causality, Failure, Guid, Log, Model, Reader, Status, TableBuilder, Value, VarType,
    Variability, VariableTable,
};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

// ---- The model ----

#[derive(Clone, Copy, Debug)]
enum Slot {
    Gain,
    Greeting,
    Name,
    Message,
    Scaled,
}

/// `message` = "<greeting>, <name>!" after each step; `scaled` = 2 * gain.
struct Greeter {
    gain: f64,
    greeting: CString,
    name: CString,
    message: CString,
    scaled: f64,
}

fn table() -> VariableTable<Slot> {
    let mut t = TableBuilder::new("Greeter", 1);
    t.add(
        "gain",
        Slot::Gain,
        VarType::Float64,
        Causality::Parameter,
        Variability::Tunable,
        Some(Value::Float64(1.5)),
        None,
        "a Real parameter",
    );
    t.add_string(
        "greeting",
        Slot::Greeting,
        Causality::Parameter,
        Variability::Tunable,
        Some("Hello & welcome"),
        "a String parameter",
    );
    t.add_string(
        "name",
        Slot::Name,
        Causality::Input,
        Variability::Discrete,
        Some("world"),
        "a String input",
    );
    t.add_string(
        "message",
        Slot::Message,
        Causality::Output,
        Variability::Discrete,
        None,
        "greeting, name! after each step",
    );
    t.add(
        "scaled",
        Slot::Scaled,
        VarType::Float64,
        Causality::Output,
        Variability::Discrete,
        None,
        None,
        "2 gain",
    );
    t.build(Guid::Hash).unwrap()
}

fn text(s: &str) -> CString {
    CString::new(s).unwrap()
}

impl Model for Greeter {
    type Slot = Slot;
    type Config = ();
    type Error = String;
    const IDENTIFIER: &'static str = "Greeter";
    const STATE_MAGIC: [u8; 8] = *b"GREETER1";

    fn configure(_resources: Option<&Path>) -> Result<(), String> {
        Ok(())
    }
    fn describe(_config: &()) -> String {
        "the greeter".into()
    }
    fn table(_config: &()) -> Result<VariableTable<Slot>, String> {
        Ok(table())
    }
    fn new(_config: &(), table: &VariableTable<Slot>) -> Self {
        let start = |name: &str| text(table.by_name(name).unwrap().string_start().unwrap());
        Greeter {
            gain: 1.5,
            greeting: start("greeting"),
            name: start("name"),
            message: CString::default(),
            scaled: 0.0,
        }
    }
    fn get(&self, slot: Slot) -> Value {
        match slot {
            Slot::Gain => Value::Float64(self.gain),
            Slot::Scaled => Value::Float64(self.scaled),
            _ => Value::Float64(f64::NAN),
        }
    }
    fn set(&mut self, slot: Slot, value: Value) {
        if let Slot::Gain = slot {
            self.gain = value.as_f64();
        }
    }
    fn get_string(&self, slot: Slot) -> &CStr {
        match slot {
            Slot::Greeting => &self.greeting,
            Slot::Name => &self.name,
            _ => &self.message,
        }
    }
    fn check_string(&self, _slot: Slot, value: &str) -> Result<(), String> {
        if value.len() > 40 {
            return Err(format!("{} bytes, at most 40", value.len()));
        }
        Ok(())
    }
    fn set_string(&mut self, slot: Slot, value: &str) {
        let value = text(value);
        match slot {
            Slot::Greeting => self.greeting = value,
            Slot::Name => self.name = value,
            _ => {}
        }
    }
    fn exit_initialization(&mut self, _start: f64, _log: &dyn Log) -> Result<Status, Failure> {
        Ok(Status::Ok)
    }
    fn do_step(&mut self, _t: f64, _h: f64, _log: &dyn Log) -> Result<Status, Failure> {
        let (g, n) = (self.greeting.to_str(), self.name.to_str());
        self.message = text(&format!("{}, {}!", g.unwrap_or(""), n.unwrap_or("")));
        self.scaled = 2.0 * self.gain;
        Ok(Status::Ok)
    }
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.gain.to_le_bytes());
        out.extend_from_slice(&self.scaled.to_le_bytes());
        for s in [&self.greeting, &self.name, &self.message] {
            put_str(out, s.to_str().unwrap_or(""));
        }
    }
    fn restore(&mut self, bytes: &[u8], _stepping: bool) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        self.gain = r.finite("gain")?;
        self.scaled = r.finite("scaled")?;
        self.greeting = text(r.str("greeting")?);
        self.name = text(r.str("name")?);
        self.message = text(r.str("message")?);
        Ok(r.finished()?)
    }
}

mod exports {
    fmi_export::export_fmi2!(super::Greeter);
    fmi_export::export_fmi3!(super::Greeter);
}
use exports::*;

const GAIN: u32 = 1;
const GREETING: u32 = 2;
const NAME: u32 = 3;
const MESSAGE: u32 = 4;
const SCALED: u32 = 5;

fn description() -> Description {
    Description {
        model_identifier: "Greeter",
        description: "String variables".into(),
        version: "1",
        generation_tool: "test",
        structured_names: false,
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.1,
        variable_step_size: true,
    }
}

// ---- FMI 2.0 ----

/// An FMI 2.0 instance without a logger.
struct Fmu2(fmi2Component);

impl Fmu2 {
    fn new() -> Fmu2 {
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        let guid = text(table().guid());
        // SAFETY: valid strings and callbacks for the call.
        let c = unsafe {
            fmi2Instantiate(
                c"greeter".as_ptr(),
                fmi2Type::CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &callbacks,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null());
        Fmu2(c)
    }

    fn get_string(&self, vr: u32) -> Result<String, fmi2Status> {
        let mut p: fmi2String = ptr::null();
        // SAFETY: one value reference, one output.
        let s = unsafe { fmi2GetString(self.0, &vr, 1, &mut p) };
        if s != fmi2Status::OK {
            return Err(s);
        }
        // SAFETY: the FMU's string, valid until the next call.
        Ok(unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string())
    }

    fn set_string(&self, vr: u32, value: *const c_char) -> fmi2Status {
        // SAFETY: one value reference, one value.
        unsafe { fmi2SetString(self.0, &vr, 1, &value) }
    }

    fn step(&self, t: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { fmi2DoStep(self.0, t, 0.5, fmi2True) }
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { fmi2FreeInstance(self.0) }
    }
}

fn initialized2() -> Fmu2 {
    let f = Fmu2::new();
    // SAFETY: live instance.
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(f.0, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2Status::OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.0), fmi2Status::OK);
        assert_eq!(fmi2ExitInitializationMode(f.0), fmi2Status::OK);
    }
    f
}

#[test]
fn the_fmi2_description_declares_string_variables_with_escaped_starts() {
    let xml = fmi_export::fmi2::model_description_xml(&description(), &table()).unwrap();
    assert!(
        xml.contains("<String start=\"Hello &amp; welcome\"/>"),
        "{xml}"
    );
    assert!(xml.contains("<String start=\"world\"/>"), "{xml}");
    // The output has no start; no variable has a unit, so no UnitDefinitions.
    assert!(xml.contains("<String/>"), "{xml}");
    assert!(!xml.contains("UnitDefinitions"), "{xml}");
    // Outputs: message (index 4) and scaled (index 5).
    assert!(xml.contains("<Unknown index=\"4\"/>") && xml.contains("<Unknown index=\"5\"/>"));
}

#[test]
fn the_fmi3_description_puts_string_starts_in_start_elements() {
    let xml = fmi_export::fmi3::model_description_xml3(&description(), &table()).unwrap();
    assert!(
        xml.contains(
            "<String name=\"greeting\" valueReference=\"2\" description=\"a String parameter\" \
             causality=\"parameter\" variability=\"tunable\" initial=\"exact\">\n      \
             <Start value=\"Hello &amp; welcome\"/>\n    </String>"
        ),
        "{xml}"
    );
    assert!(xml.contains("<String name=\"message\" valueReference=\"4\""));
    // time after the table's value references 1..=5.
    assert!(xml.contains("<Float64 name=\"time\" valueReference=\"6\""));
}

#[test]
fn fmi2_strings_read_start_values_set_and_step() {
    let f = initialized2();
    assert_eq!(f.get_string(GREETING).unwrap(), "Hello & welcome");
    assert_eq!(f.get_string(NAME).unwrap(), "world");
    assert_eq!(f.get_string(MESSAGE).unwrap(), "");
    assert_eq!(f.set_string(NAME, c"Ada".as_ptr()), fmi2Status::OK);
    assert_eq!(f.step(0.0), fmi2Status::OK);
    assert_eq!(f.get_string(MESSAGE).unwrap(), "Hello & welcome, Ada!");
    // Several at once, in the caller's order.
    let vrs = [MESSAGE, NAME];
    let mut out = [ptr::null::<c_char>(); 2];
    // SAFETY: two references, two outputs.
    assert_eq!(
        unsafe { fmi2GetString(f.0, vrs.as_ptr(), 2, out.as_mut_ptr()) },
        fmi2Status::OK
    );
    // SAFETY: the FMU's strings, valid until the next call.
    let got: Vec<_> = out
        .iter()
        .map(|&p| unsafe { CStr::from_ptr(p) }.to_str().unwrap())
        .collect();
    assert_eq!(got, ["Hello & welcome, Ada!", "Ada"]);
}

#[test]
fn fmi2_string_refusals_change_nothing() {
    let f = initialized2();
    // An output, a Real, a NULL, text the model refuses, bytes that are not UTF-8.
    assert_eq!(f.set_string(MESSAGE, c"x".as_ptr()), fmi2Status::Error);
    assert_eq!(f.set_string(GAIN, c"x".as_ptr()), fmi2Status::Error);
    assert_eq!(f.set_string(NAME, ptr::null()), fmi2Status::Error);
    let long = text(&"x".repeat(41));
    assert_eq!(f.set_string(NAME, long.as_ptr()), fmi2Status::Error);
    let latin1 = [0xe9u8, 0];
    assert_eq!(
        f.set_string(NAME, latin1.as_ptr() as *const c_char),
        fmi2Status::Error
    );
    // All or nothing: a good value before a bad one is not written either.
    let vrs = [NAME, MESSAGE];
    let vals = [c"Bob".as_ptr(), c"x".as_ptr()];
    // SAFETY: two references, two values.
    assert_eq!(
        unsafe { fmi2SetString(f.0, vrs.as_ptr(), 2, vals.as_ptr()) },
        fmi2Status::Error
    );
    assert_eq!(f.get_string(NAME).unwrap(), "world");
    // A Real variable through the String getter, a String through the Real one.
    assert_eq!(f.get_string(GAIN), Err(fmi2Status::Error));
    let mut x = 0.0;
    // SAFETY: one reference, one output.
    assert_eq!(
        unsafe { fmi2GetReal(f.0, &NAME, 1, &mut x) },
        fmi2Status::Error
    );
}

#[test]
fn fmi2_fmu_states_keep_the_text_and_serialize_it() {
    let f = initialized2();
    assert_eq!(f.set_string(NAME, c"Ada".as_ptr()), fmi2Status::OK);
    assert_eq!(f.step(0.0), fmi2Status::OK);
    let mut state: fmi2FMUstate = ptr::null_mut();
    // SAFETY: live instance; the state is freed below.
    unsafe { assert_eq!(fmi2GetFMUstate(f.0, &mut state), fmi2Status::OK) };
    assert_eq!(f.set_string(NAME, c"Bob".as_ptr()), fmi2Status::OK);
    assert_eq!(f.step(0.5), fmi2Status::OK);
    assert_eq!(f.get_string(MESSAGE).unwrap(), "Hello & welcome, Bob!");
    // SAFETY: a state of this instance.
    unsafe { assert_eq!(fmi2SetFMUstate(f.0, state), fmi2Status::OK) };
    assert_eq!(f.get_string(NAME).unwrap(), "Ada");
    assert_eq!(f.get_string(MESSAGE).unwrap(), "Hello & welcome, Ada!");

    // The bytes restore the same text in another instance.
    let mut size = 0;
    // SAFETY: a state of this instance; the buffer holds `size` bytes.
    let bytes = unsafe {
        assert_eq!(
            fmi2SerializedFMUstateSize(f.0, state, &mut size),
            fmi2Status::OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(f.0, state, bytes.as_mut_ptr() as *mut fmi2Byte, size),
            fmi2Status::OK
        );
        bytes
    };
    let g = Fmu2::new();
    let mut copy: fmi2FMUstate = ptr::null_mut();
    // SAFETY: the buffer holds `size` bytes; the states are freed here.
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(g.0, bytes.as_ptr() as *const fmi2Byte, size, &mut copy),
            fmi2Status::OK
        );
        assert_eq!(fmi2SetFMUstate(g.0, copy), fmi2Status::OK);
        assert_eq!(fmi2FreeFMUstate(g.0, &mut copy), fmi2Status::OK);
        assert_eq!(fmi2FreeFMUstate(f.0, &mut state), fmi2Status::OK);
    }
    assert_eq!(g.get_string(MESSAGE).unwrap(), "Hello & welcome, Ada!");
    // Damaged text is refused: a state whose name is not UTF-8 (checksum recomputed).
    let mut bad = bytes.clone();
    let at = bad
        .windows(3)
        .position(|w| w == b"Ada")
        .expect("the name in the bytes");
    bad[at] = 0xff;
    let body = bad.len() - 32;
    let digest = sha256(&bad[..body]);
    bad[body..].copy_from_slice(&digest);
    let mut refused: fmi2FMUstate = ptr::null_mut();
    // SAFETY: the buffer holds its length.
    let s = unsafe {
        fmi2DeSerializeFMUstate(
            g.0,
            bad.as_ptr() as *const fmi2Byte,
            bad.len(),
            &mut refused,
        )
    };
    assert_eq!(s, fmi2Status::Error);
    assert!(refused.is_null());
}

/// SHA-256, written out (FIPS 180-4) so that the test does not lean on the frame's crate.
fn sha256(data: &[u8]) -> [u8; 32] {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
        0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&((data.len() as u64) * 8).to_be_bytes());
    for chunk in msg.chunks(64) {
        let mut w = [0u32; 64];
        for i in 0..16 {
            w[i] = u32::from_be_bytes(chunk[4 * i..4 * i + 4].try_into().unwrap());
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16]
                .wrapping_add(s0)
                .wrapping_add(w[i - 7])
                .wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for i in 0..64 {
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K[i])
                .wrapping_add(w[i]);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            hh = g;
            g = f;
            f = e;
            e = d.wrapping_add(t1);
            d = c;
            c = b;
            b = a;
            a = t1.wrapping_add(t2);
        }
        for (x, y) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *x = x.wrapping_add(y);
        }
    }
    let mut out = [0u8; 32];
    for (i, x) in h.iter().enumerate() {
        out[4 * i..4 * i + 4].copy_from_slice(&x.to_be_bytes());
    }
    out
}

// ---- FMI 3.0 ----

type Log3 = Mutex<Vec<String>>;

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: env is the test's Log3; the message is NUL-terminated.
    unsafe {
        let log = &*(env as *const Log3);
        let text = CStr::from_ptr(message).to_string_lossy().into_owned();
        log.lock().unwrap().push(text);
    }
}

fn instantiate3(log: &Log3) -> fmi3Instance {
    let token = text(table().guid());
    // SAFETY: valid strings; the log outlives the instance.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"greeter".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            fmi3False,
            fmi3False,
            fmi3False,
            fmi3False,
            ptr::null(),
            0,
            log as *const Log3 as *mut c_void,
            Some(log_message),
            None,
        )
    };
    assert!(!c.is_null(), "{:?}", log.lock().unwrap());
    c
}

fn get_string3(c: fmi3Instance, vr: u32) -> String {
    let mut p: fmi3String = ptr::null();
    // SAFETY: one reference, one value.
    assert_eq!(
        unsafe { fmi3GetString(c, &vr, 1, &mut p, 1) },
        fmi3Status(0)
    );
    // SAFETY: the FMU's string, valid until the next call.
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

#[test]
fn fmi3_strings_set_get_refuse_and_name_the_call() {
    let log = Log3::default();
    let c = instantiate3(&log);
    // SAFETY: live instance, freed at the end.
    unsafe {
        let ok = fmi3Status(0);
        let error = fmi3Status(3);
        assert_eq!(fmi3SetString(c, &NAME, 1, &c"Ada".as_ptr(), 1), ok);
        assert_eq!(
            fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            ok
        );
        assert_eq!(get_string3(c, NAME), "Ada");
        assert_eq!(fmi3ExitInitializationMode(c), ok);
        let (mut a, mut b, mut d, mut last) = (1, 1, 1, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.5, fmi3True, &mut a, &mut b, &mut d, &mut last),
            ok
        );
        assert_eq!(get_string3(c, MESSAGE), "Hello & welcome, Ada!");
        assert_eq!(fmi3SetString(c, &NAME, 1, &ptr::null(), 1), error);
        assert_eq!(fmi3SetString(c, &SCALED, 1, &c"2".as_ptr(), 1), error);
        // time (value reference 6) is a Float64 and is never set.
        assert_eq!(fmi3SetString(c, &6, 1, &c"2".as_ptr(), 1), error);
        let messages = log.lock().unwrap().clone();
        assert!(
            messages
                .iter()
                .any(|m| m.starts_with("fmi3SetString: values[0] is NULL")),
            "{messages:?}"
        );
        assert!(
            messages.iter().any(|m| m.contains(
                "value reference 5 is scaled, a Float64 variable, not a String; use \
                 fmi3GetFloat64/fmi3SetFloat64"
            )),
            "{messages:?}"
        );
        assert!(
            messages
                .iter()
                .any(|m| m.contains("value reference 6 is time, the independent variable")),
            "{messages:?}"
        );
        assert_eq!(get_string3(c, NAME), "Ada");
        fmi3FreeInstance(c);
    }
}

#[test]
fn getting_and_setting_values_allocates_nothing() {
    let f = initialized2();
    let log = Log3::default();
    let c3 = instantiate3(&log);
    // SAFETY: live instances.
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(c3, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status(0)
        );
        assert_eq!(fmi3ExitInitializationMode(c3), fmi3Status(0));
    }
    let reals = [GAIN, SCALED];
    let mut x = [0.0; 2];
    let mut p = [ptr::null::<c_char>(); 2];
    let strings = [NAME, GREETING];
    let before = allocations();
    for i in 0..1000 {
        let gain = 1.0 + i as f64;
        // SAFETY: the arrays hold the counts given.
        unsafe {
            assert_eq!(fmi2SetReal(f.0, &GAIN, 1, &gain), fmi2Status::OK);
            assert_eq!(
                fmi2GetReal(f.0, reals.as_ptr(), 2, x.as_mut_ptr()),
                fmi2Status::OK
            );
            assert_eq!(
                fmi2GetString(f.0, strings.as_ptr(), 2, p.as_mut_ptr()),
                fmi2Status::OK
            );
            assert_eq!(fmi3SetFloat64(c3, &GAIN, 1, &gain, 1), fmi3Status(0));
            assert_eq!(
                fmi3GetFloat64(c3, reals.as_ptr(), 2, x.as_mut_ptr(), 2),
                fmi3Status(0)
            );
            assert_eq!(
                fmi3GetString(c3, strings.as_ptr(), 2, p.as_mut_ptr(), 2),
                fmi3Status(0)
            );
        }
        assert_eq!(x[0], gain);
    }
    let allocations = allocations() - before;
    println!("allocations in 1000 rounds of 6 get/set calls: {allocations}");
    assert_eq!(allocations, 0);
    // SAFETY: freed once.
    unsafe { fmi3FreeInstance(c3) };
}
