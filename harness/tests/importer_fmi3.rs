//! The FMI 3.0 model description module: what it reads from a valid description (defaults,
//! aliases, String starts, unsupported types, value-reference links), and a clear error
//! naming the line, element and field for each malformed one (and the file, through
//! `Fmu::read_model_description`).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use std::io::Write;

use harness::fmu::model_description::parse;
use harness::fmu::{Causality, FmiVersion, Fmu, Initial, Value, Variability, VariableType};

const VALID: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="0.1" canGetAndSetFMUState="true"/>
  <TypeDefinitions>
    <Float64Type name="Length" unit="m"/>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="3"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" initial="exact" start="1" declaredType="Length">
      <Alias name="x_alias" description="another name"/>
    </Float64>
    <Float64 name="der(x)" valueReference="2" derivative="1"/>
    <Float64 name="k" valueReference="3" causality="parameter" start="2.5"/>
    <Int32 name="n" valueReference="4" causality="input" start="-3"/>
    <Boolean name="b" valueReference="5" causality="output"/>
    <String name="s" valueReference="6" causality="parameter" variability="fixed"><Start value="hello"/></String>
    <UInt8 name="u" valueReference="7" causality="input" start="1"/>
    <Float64 name="arr" valueReference="8" causality="input" start="1 2"><Dimension start="2"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="5" dependencies="4"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="5"/>
  </ModelStructure>
</fmiModelDescription>
"#;

#[test]
fn reads_a_valid_description_as_fmpy_does() {
    let md = parse(VALID).unwrap();
    assert_eq!(md.version, FmiVersion::Fmi3);
    assert_eq!(md.guid, "{tok}");
    assert_eq!(md.co_simulation.fixed_internal_step_size, Some(0.1));
    assert!(md.co_simulation.can_get_and_set_fmu_state);
    let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
    // The alias comes after every declared variable, as fmpy appends it.
    assert_eq!(
        names,
        ["time", "x", "der(x)", "k", "n", "b", "s", "u", "arr", "x_alias"]
    );
    let v = |name: &str| md.variable(name).unwrap();
    assert_eq!(v("x_alias").value_reference, 1);
    assert_eq!(v("x_alias").description.as_deref(), Some("another name"));
    assert_eq!(v("x").start, Some(Value::Real(1.0)));
    assert_eq!(v("der(x)").derivative, Some(1));
    assert_eq!(md.derivatives, [2]);
    assert_eq!(md.outputs, [1, 5]);
    // Default variability: fixed for parameters, continuous for floats, discrete otherwise.
    assert_eq!(v("k").variability, Variability::Fixed);
    assert_eq!(v("k").initial, Some(Initial::Exact));
    assert_eq!(v("der(x)").variability, Variability::Continuous);
    assert_eq!(v("der(x)").causality, Causality::Local);
    assert_eq!(v("n").variability, Variability::Discrete);
    assert_eq!(v("n").ty, VariableType::Integer);
    assert_eq!(v("n").start, Some(Value::Integer(-3)));
    assert_eq!(v("b").initial, Some(Initial::Calculated));
    assert_eq!(v("s").start, Some(Value::String("hello".into())));
    assert_eq!(v("u").ty, VariableType::UInt8);
    assert_eq!(v("u").type_name, "UInt8");
    assert_eq!(v("u").start, Some(Value::UInt64(1)));
    assert_eq!(v("u").parse_value("2"), Ok(Value::UInt64(2)));
    // Arrays: read and listed, but not written or recorded.
    assert_eq!(v("arr").ty, VariableType::Unsupported);
    assert_eq!(v("arr").type_name, "Float64 array");
    let e = v("arr").parse_value("2").unwrap_err().to_string();
    assert!(
        e.contains("\"arr\"") && e.contains("(line 19) is a Float64 array"),
        "{e}"
    );
}

/// A description with one variable of every FMI 3.0 scalar type; `{starts}` is replaced by
/// the start attributes, one per type in `TYPES` order.
const EVERY_TYPE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <EnumerationType name="Option"><Item name="a" value="1"/><Item name="b" value="2"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float32 name="f32" valueReference="1" causality="input" start="0.1"/>
    <Int8 name="i8" valueReference="2" causality="input" start="-128"/>
    <UInt8 name="u8" valueReference="3" causality="input" start="255"/>
    <Int16 name="i16" valueReference="4" causality="input" start="-32768"/>
    <UInt16 name="u16" valueReference="5" causality="input" start="65535"/>
    <UInt32 name="u32" valueReference="6" causality="input" start="4294967295"/>
    <Int64 name="i64" valueReference="7" causality="input" start="-9223372036854775808"/>
    <UInt64 name="u64" valueReference="8" causality="input" start="18446744073709551615"/>
    <Enumeration name="e" valueReference="9" causality="input" declaredType="Option" start="2"/>
    <Binary name="bin" valueReference="10" causality="input"><Start value="666f6f"/></Binary>
    <Clock name="clk" valueReference="11" causality="input"/>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
"#;

#[test]
fn every_fmi3_scalar_type_is_read_with_its_start_value() {
    let md = parse(EVERY_TYPE).unwrap();
    let v = |name: &str| md.variable(name).unwrap();
    let expect = [
        ("f32", VariableType::Float32, Value::Float32(0.1)),
        ("i8", VariableType::Int8, Value::Int64(-128)),
        ("u8", VariableType::UInt8, Value::UInt64(255)),
        ("i16", VariableType::Int16, Value::Int64(-32768)),
        ("u16", VariableType::UInt16, Value::UInt64(65535)),
        ("u32", VariableType::UInt32, Value::UInt64(4_294_967_295)),
        ("i64", VariableType::Int64, Value::Int64(i64::MIN)),
        ("u64", VariableType::UInt64, Value::UInt64(u64::MAX)),
        ("e", VariableType::Enumeration64, Value::Int64(2)),
    ];
    for (name, ty, start) in expect {
        assert_eq!(v(name).ty, ty, "{name}");
        assert_eq!(v(name).start, Some(start), "{name}");
        let variability = if ty == VariableType::Float32 {
            Variability::Continuous
        } else {
            Variability::Discrete
        };
        assert_eq!(v(name).variability, variability, "{name}");
    }
    assert_eq!(v("e").declared_type.as_deref(), Some("Option"));
    assert_eq!(v("e").type_name, "Enumeration");
    // Binary and Clock are listed (and left out of results, as fmpy leaves them out).
    assert_eq!(v("bin").ty, VariableType::Binary);
    assert_eq!(v("bin").start, Some(Value::String("666f6f".into())));
    assert_eq!(v("clk").ty, VariableType::Clock);
    // Start values given as text: Python's int() and float(), in the C type's range.
    assert_eq!(v("f32").parse_value("1e-5"), Ok(Value::Float32(1e-5)));
    assert_eq!(v("i8").parse_value(" 127 "), Ok(Value::Int64(127)));
    for (name, text, expected) in [
        ("i8", "128", "an 8-bit integer"),
        ("u8", "-1", "an unsigned 8-bit integer"),
        ("i16", "1.5", "a 16-bit integer"),
        ("u32", "4294967296", "an unsigned 32-bit integer"),
        ("u64", "18446744073709551616", "an unsigned 64-bit integer"),
        ("e", "x", "a 64-bit integer"),
        ("f32", "fast", "a number"),
    ] {
        let e = v(name).parse_value(text).unwrap_err().to_string();
        assert!(
            e.contains(&format!("{text:?} is not {expected}")) && e.contains(name),
            "{name}: {e}"
        );
    }
    let e = v("bin").parse_value("00").unwrap_err().to_string();
    assert!(e.contains("is a Binary"), "{e}");
}

#[test]
fn a_malformed_start_of_each_new_type_names_line_element_and_attribute() {
    let cases = [
        (
            "start=\"0.1\"",
            "start=\"0.1x\"",
            8,
            "Float32",
            "f32",
            "a number",
        ),
        (
            "start=\"-128\"",
            "start=\"-129\"",
            9,
            "Int8",
            "i8",
            "an 8-bit integer",
        ),
        (
            "start=\"255\"",
            "start=\"256\"",
            10,
            "UInt8",
            "u8",
            "an unsigned 8-bit integer",
        ),
        (
            "start=\"-32768\"",
            "start=\"1e3\"",
            11,
            "Int16",
            "i16",
            "a 16-bit integer",
        ),
        (
            "start=\"65535\"",
            "start=\"-1\"",
            12,
            "UInt16",
            "u16",
            "an unsigned 16-bit integer",
        ),
        (
            "start=\"4294967295\"",
            "start=\"4294967296\"",
            13,
            "UInt32",
            "u32",
            "an unsigned 32-bit integer",
        ),
        (
            "start=\"-9223372036854775808\"",
            "start=\"-9223372036854775809\"",
            14,
            "Int64",
            "i64",
            "a 64-bit integer",
        ),
        (
            "start=\"18446744073709551615\"",
            "start=\"true\"",
            15,
            "UInt64",
            "u64",
            "an unsigned 64-bit integer",
        ),
        (
            "start=\"2\"",
            "start=\"two\"",
            16,
            "Enumeration",
            "e",
            "a 64-bit integer",
        ),
    ];
    for (from, to, line, element, name, expected) in cases {
        assert!(EVERY_TYPE.contains(from), "{from}");
        let xml = EVERY_TYPE.replacen(from, to, 1);
        let e = parse(&xml).expect_err(to).to_string();
        let text = to.trim_start_matches("start=");
        for part in [
            format!("line {line}"),
            format!("<{element}>"),
            format!("variable {name:?}"),
            format!("start {text} is not {expected}"),
        ] {
            assert!(e.contains(&part), "{e:?} lacks {part:?}");
        }
    }
}

/// `VALID` with `from` replaced by `to` must be refused with an error containing `expect`.
fn refused(from: &str, to: &str, expect: &[&str]) {
    assert!(VALID.contains(from), "the fixture has no {from:?}");
    let xml = VALID.replacen(from, to, 1);
    let e = parse(&xml)
        .expect_err(&format!("accepted with {to:?}"))
        .to_string();
    for part in expect {
        assert!(e.contains(part), "{e:?} lacks {part:?}");
    }
}

#[test]
fn malformed_descriptions_are_refused_naming_line_and_field() {
    refused(
        r#" instantiationToken="{tok}""#,
        "",
        &[
            "line 2",
            "<fmiModelDescription>",
            "instantiationToken is missing",
        ],
    );
    refused(
        r#"<Int32 name="n" valueReference="4" causality="input" start="-3"/>"#,
        r#"<ScalarVariable name="n" valueReference="4"><Integer/></ScalarVariable>"#,
        &["line 15", "<ScalarVariable>", "is FMI 2.0"],
    );
    refused(
        r#"<UInt8 name="u""#,
        r#"<Float128 name="u""#,
        &["<Float128>", "not an FMI 3.0 variable type"],
    );
    refused(
        r#"<Boolean name="b" valueReference="5""#,
        r#"<Boolean name="b" valueReference="4""#,
        &[
            "variable \"b\"",
            "valueReference 4 is also that of \"n\"",
            "unique",
        ],
    );
    refused(
        r#"<Int32 name="n" valueReference="4" causality="input""#,
        r#"<Int32 name="n" valueReference="4" causality="input" variability="continuous""#,
        &[
            "variable \"n\"",
            "variability=\"continuous\" is only for Float32 and Float64",
        ],
    );
    refused(
        r#"<Output valueReference="1"/>"#,
        r#"<Output valueReference="99"/>"#,
        &[
            "<Output>",
            "valueReference 99 is not the valueReference of any variable",
        ],
    );
    refused(
        r#"<Output valueReference="1"/>"#,
        r#"<Output valueReference="4"/>"#,
        &["<Output>", "variable \"n\"", "is not an output"],
    );
    refused(
        r#"dependencies="4""#,
        r#"dependencies="4 x""#,
        &["<Output>", "\"x\" is not an unsigned integer"],
    );
    refused(
        r#"start="2.5""#,
        r#"start="fast""#,
        &["variable \"k\"", "start \"fast\" is not a number"],
    );
    refused(
        r#"<Float64 name="k" valueReference="3""#,
        r#"<Float64 name="k""#,
        &["variable \"k\"", "valueReference is missing"],
    );
    refused(
        r#"derivative="1""#,
        r#"derivative="42""#,
        &["derivative 42 is not the valueReference of any variable"],
    );
    refused(
        r#"<Float64 name="k" valueReference="3" causality="parameter""#,
        r#"<Float64 name="k" valueReference="3" causality="parameter" variability="continuous""#,
        &[
            "variable \"k\"",
            "causality=\"parameter\" with variability=\"continuous\" is not allowed by FMI 3.0",
        ],
    );
    refused(
        r#"causality="input" start="-3""#,
        r#"causality="sideways" start="-3""#,
        &["variable \"n\"", "causality \"sideways\" is not one of"],
    );
    refused(
        r#"fixedInternalStepSize="0.1""#,
        r#"fixedInternalStepSize="-1""#,
        &[
            "<CoSimulation>",
            "fixedInternalStepSize=-1 must be positive",
        ],
    );
    refused(
        r#"declaredType="Length""#,
        r#"declaredType="Width""#,
        &["variable \"x\"", "declaredType \"Width\" is not defined"],
    );
    refused(
        r#"<Float64Type name="Length" unit="m"/>"#,
        r#"<Int32Type name="Length"/>"#,
        &["declaredType \"Length\" is a Int32Type, the variable a Float64"],
    );
    refused(
        r#"<Start value="hello"/>"#,
        r#"<Start/>"#,
        &["<Start>", "the attribute value is missing"],
    );
    refused(
        r#"<Alias name="x_alias" description="another name"/>"#,
        r#"<Alias name="k"/>"#,
        &["variable \"k\"", "the name is already used"],
    );
    refused(
        r#"<CoSimulation modelIdentifier="M""#,
        r#"<ModelExchange modelIdentifier="M""#,
        &["no <CoSimulation> element"],
    );
    refused(
        r#"fmiVersion="3.0""#,
        r#"fmiVersion="3.9""#,
        &["fmiVersion is \"3.9\"", "FMI 3.0 (\"3.0\")"],
    );
}

/// An FMU at `path` holding only `xml` as its model description.
fn archive(path: &std::path::Path, xml: &str) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.finish().unwrap();
}

#[test]
fn the_error_names_the_fmu_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken3.fmu");
    archive(
        &path,
        &VALID.replacen(r#"start="2.5""#, r#"start="fast""#, 1),
    );
    let e = Fmu::read_model_description(&path).unwrap_err().to_string();
    assert!(
        e.contains("broken3.fmu: modelDescription.xml: line 14: <Float64>: variable \"k\": start \"fast\" is not a number"),
        "{e}"
    );
}

#[test]
fn a_model_exchange_only_fmu_is_described_and_refused_for_simulation() {
    let xml = VALID.replacen(
        r#"<CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="0.1" canGetAndSetFMUState="true"/>"#,
        r#"<ModelExchange modelIdentifier="M_me"/>"#,
        1,
    );
    let md = harness::fmu::model_description::parse_any(&xml).unwrap();
    assert!(!md.has_co_simulation);
    assert_eq!(md.model_exchange.as_deref(), Some("M_me"));
    assert_eq!(md.variables.len(), 10);
    let e = parse(&xml).unwrap_err().to_string();
    assert!(e.contains("Model Exchange only"), "{e}");
    // Neither element: not an FMU this importer can describe.
    let neither = xml.replacen(r#"<ModelExchange modelIdentifier="M_me"/>"#, "", 1);
    let e = harness::fmu::model_description::parse_any(&neither)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no <CoSimulation> element (nor <ModelExchange>)"),
        "{e}"
    );

    // Through the command line, as `fmpy info` ("FMI Type  Model Exchange").
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("me3.fmu");
    archive(&path, &xml);
    let harness = |command: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
            .arg(command)
            .arg(&path)
            .output()
            .unwrap()
    };
    let out = harness("info");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("FMI version               3.0\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("FMI type                  Model Exchange\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Model identifier          M_me\n"),
        "{stdout}"
    );
    let out = harness("simulate");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("Model Exchange only"), "{stderr}");
}
