//! Opening FMUs: the Feedthrough FMU, and each broken archive gives an error naming the file
//! and the problem.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;

use std::path::{Path, PathBuf};

use harness::fmu::{Causality, Fmu, FmuError, Initial, Value, Variability, VariableType};
use importer_support::{feedthrough_fmu, open_err, pack_variant, scratch};

/// Copy the entries of the Feedthrough FMU into a new archive `name`, letting `edit` drop
/// (None) or replace the bytes of each entry, then add `extra` entries.
fn rezip(
    name: &str,
    edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>,
    extra: &[(&str, &[u8])],
) -> PathBuf {
    importer_support::rezip(
        feedthrough_fmu(),
        &scratch().join(name),
        |entry, bytes| edit(entry, bytes).map(|bytes| (entry.to_owned(), bytes)),
        extra,
    )
}

/// A variant whose modelDescription.xml is `f(original)`.
fn with_model_description(name: &str, f: impl Fn(&str) -> String) -> PathBuf {
    importer_support::with_model_description(feedthrough_fmu(), &scratch().join(name), f)
}

#[test]
fn opens_the_feedthrough_fmu_and_reads_its_description() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "Feedthrough");
    assert_eq!(md.guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}");
    assert_eq!(md.co_simulation.model_identifier, "Feedthrough");
    assert!(md.co_simulation.can_handle_variable_communication_step_size);
    assert!(md.co_simulation.can_get_and_set_fmu_state && md.co_simulation.can_serialize_fmu_state);
    assert!(
        !md.co_simulation.can_interpolate_inputs
            && !md.co_simulation.provides_directional_derivative
    );
    let experiment = md.default_experiment.unwrap();
    assert_eq!(
        (
            experiment.start_time,
            experiment.stop_time,
            experiment.tolerance,
            experiment.step_size
        ),
        (Some(0.0), Some(2.0), None, Some(0.1))
    );
    assert_eq!(md.variables.len(), 12);
    // ModelStructure/Outputs, 0-based: the 4th, 6th, 8th, 10th, 11th and 12th variables.
    assert_eq!(md.outputs, vec![3, 5, 7, 9, 10, 11]);
    assert_eq!(md.initial_unknowns, md.outputs);
    let outputs: Vec<&str> = md.output_variables().map(|v| v.name.as_str()).collect();
    assert_eq!(
        outputs,
        [
            "Float64_continuous_output",
            "Float64_discrete_output",
            "Int32_output",
            "Boolean_output",
            "Float64_parameter_sum",
            "String_output"
        ]
    );

    let tunable = md.variable("Float64_tunable_parameter").unwrap();
    assert_eq!(
        (
            tunable.value_reference,
            tunable.causality,
            tunable.variability
        ),
        (2, Causality::Parameter, Variability::Tunable)
    );
    assert_eq!(
        tunable.initial,
        Some(Initial::Exact),
        "the default initial of a parameter"
    );
    assert_eq!(tunable.start, Some(Value::Real(0.0)));
    let boolean = md.variable("Boolean_input").unwrap();
    assert_eq!(
        (boolean.ty, boolean.variability, boolean.start.clone()),
        (
            VariableType::Boolean,
            Variability::Discrete,
            Some(Value::Boolean(false))
        )
    );
    let out = md.variable("Int32_output").unwrap();
    assert_eq!(
        (out.ty, out.initial, out.start.clone()),
        (VariableType::Integer, Some(Initial::Calculated), None)
    );
    assert!(md.variable("no_such_variable").is_none());

    assert!(
        fmu.resource_uri().starts_with("file:///") && fmu.resource_uri().ends_with("/resources")
    );
    assert_eq!(fmu.platform_and_version(), ("default", "2.0"));
    assert!(fmu
        .unpacked_dir()
        .join("binaries/linux64/Feedthrough.so")
        .is_file());
}

#[test]
fn the_unpacked_directory_goes_away_with_the_last_user() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let dir = fmu.unpacked_dir().to_owned();
    let instance = fmu.instantiate("keeps_it", false).unwrap();
    drop(fmu);
    assert!(dir.is_dir(), "an instance keeps the unpacked FMU alive");
    drop(instance);
    assert!(!dir.exists());
}

#[test]
fn a_zip_slip_entry_is_refused_before_anything_is_written() {
    let escaped = scratch().join("escaped.txt");
    let fmu = rezip(
        "slip.fmu",
        |_, b| Some(b),
        &[("resources/../../escaped.txt", b"gotcha")],
    );
    let e = open_err(&fmu);
    assert!(
        e.contains("resources/../../escaped.txt") && e.contains("zip-slip"),
        "{e}"
    );
    assert!(!escaped.exists());
    // Written after the legal entries: nothing at all may have been unpacked.
    let fmu = rezip(
        "slip2.fmu",
        |_, b| Some(b),
        &[("../escaped.txt", b"gotcha")],
    );
    assert!(open_err(&fmu).contains("zip-slip"));
    assert!(!escaped.exists());
}

#[test]
fn an_absolute_entry_is_refused() {
    let fmu = rezip(
        "absolute.fmu",
        |_, b| Some(b),
        &[("/tmp/harness-absolute-entry.txt", b"x")],
    );
    let e = open_err(&fmu);
    assert!(e.contains("absolute path"), "{e}");
    assert!(!Path::new("/tmp/harness-absolute-entry.txt").exists());
}

#[test]
fn a_file_that_is_not_a_zip_is_refused() {
    let path = scratch().join("not_a_zip.fmu");
    std::fs::write(&path, "this is not an archive").unwrap();
    assert!(open_err(&path).contains("not an FMU: cannot read it as a zip archive"));
    let missing = scratch().join("missing.fmu");
    assert!(open_err(&missing).contains("cannot open the FMU"));
}

#[test]
fn an_archive_without_model_description_is_refused() {
    let fmu = rezip(
        "no_md.fmu",
        |name, b| (name != "modelDescription.xml").then_some(b),
        &[],
    );
    assert!(open_err(&fmu).contains("no modelDescription.xml"));
    let e = Fmu::read_model_description(&fmu).err().unwrap().to_string();
    assert!(e.contains("no modelDescription.xml"), "{e}");
}

#[test]
fn broken_xml_is_refused_with_its_position() {
    let fmu = with_model_description("broken_xml.fmu", |xml| {
        xml.replacen("</ModelVariables>", "</ModelVariable>", 1)
    });
    let e = open_err(&fmu);
    assert!(
        e.contains("modelDescription.xml: not well-formed XML"),
        "{e}"
    );
    assert!(e.contains("ModelVariable"), "names the bad tag: {e}");
}

#[test]
fn a_wrong_fmi_version_is_refused() {
    for version in ["1.0", "4.0"] {
        let fmu = with_model_description(&format!("fmi{version}.fmu"), |xml| {
            xml.replace("fmiVersion=\"2.0\"", &format!("fmiVersion=\"{version}\""))
        });
        let e = open_err(&fmu);
        assert!(
            e.contains(&format!("fmiVersion is \"{version}\"")) && e.contains("only FMI 2.0"),
            "{e}"
        );
    }
}

#[test]
fn a_model_without_co_simulation_is_refused() {
    let fmu = with_model_description("model_exchange_only.fmu", |xml| {
        let start = xml.find("<CoSimulation").unwrap();
        let end = start + xml[start..].find("/>").unwrap() + 2;
        format!(
            "{}<ModelExchange modelIdentifier=\"Feedthrough\"/>{}",
            &xml[..start],
            &xml[end..]
        )
    });
    let e = open_err(&fmu);
    assert!(e.contains("no <CoSimulation> element"), "{e}");
}

#[test]
fn bad_attributes_are_refused_with_line_and_variable() {
    let fmu = with_model_description("bad_vr.fmu", |xml| {
        xml.replacen("valueReference=\"7\"", "valueReference=\"seven\"", 1)
    });
    let e = open_err(&fmu);
    assert!(
        e.contains("valueReference=\"seven\" is not an unsigned integer") && e.contains("line "),
        "{e}"
    );
    let fmu = with_model_description("bad_combination.fmu", |xml| {
        xml.replacen(
            "causality=\"input\" variability=\"continuous\"",
            "causality=\"input\" variability=\"constant\"",
            1,
        )
    });
    let e = open_err(&fmu);
    assert!(
        e.contains("Float64_continuous_input") && e.contains("not allowed by FMI 2.0"),
        "{e}"
    );
    let fmu = with_model_description("bad_identifier.fmu", |xml| {
        xml.replacen(
            "modelIdentifier=\"Feedthrough\"",
            "modelIdentifier=\"../../lib/evil\"",
            1,
        )
    });
    assert!(open_err(&fmu).contains("is not a valid file name"));
}

#[test]
fn a_missing_binary_is_refused_naming_the_library() {
    let fmu = rezip(
        "no_binary.fmu",
        |name, b| (!name.ends_with(".so")).then_some(b),
        &[],
    );
    let e = open_err(&fmu);
    assert!(
        e.contains("binaries/linux64/Feedthrough.so: there is no such file"),
        "{e}"
    );
}

#[test]
fn a_binary_that_is_not_a_library_is_refused() {
    let fmu = rezip(
        "garbage_binary.fmu",
        |name, b| {
            if name.ends_with(".so") {
                Some(b"not an ELF file".to_vec())
            } else {
                Some(b)
            }
        },
        &[],
    );
    let e = open_err(&fmu);
    assert!(
        e.contains("binaries/linux64/Feedthrough.so: cannot load it"),
        "{e}"
    );
}

/// A shared library exporting all fmi2 functions but `missing`, compiled with the C compiler.
fn stub_library(missing: &str) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let mut c = String::new();
    for name in fmi::co_simulation_symbols().filter(|n| *n != missing) {
        c.push_str(&format!("int {name}(void) {{ return 3; }}\n"));
    }
    let source = dir.path().join("stub.c");
    std::fs::write(&source, c).unwrap();
    let library = dir.path().join("stub.so");
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = std::process::Command::new(compiler)
        .args(["-shared", "-fPIC", "-o"])
        .arg(&library)
        .arg(&source)
        .status()
        .unwrap();
    assert!(status.success());
    std::fs::read(library).unwrap()
}

#[test]
fn a_missing_symbol_is_refused_naming_it() {
    let stub = stub_library("fmi2GetDirectionalDerivative");
    let fmu = rezip(
        "missing_symbol.fmu",
        |name, b| {
            if name.ends_with(".so") {
                Some(stub.clone())
            } else {
                Some(b)
            }
        },
        &[],
    );
    let e = open_err(&fmu);
    assert!(
        e.contains("binaries/linux64/Feedthrough.so does not export fmi2GetDirectionalDerivative"),
        "{e}"
    );
    match Fmu::open(&fmu) {
        Err(FmuError::MissingSymbols { symbols, .. }) => {
            assert_eq!(symbols, ["fmi2GetDirectionalDerivative"])
        }
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn a_guid_mismatch_fails_instantiation_with_the_fmus_message() {
    let fmu_path = pack_variant(
        "wrong_guid.fmu",
        Some("{00000000-0000-0000-0000-000000000000}"),
        None,
    );
    let fmu = Fmu::open(&fmu_path).unwrap();
    let e = match fmu.instantiate("guid_check", false) {
        Ok(_) => panic!("instantiated with a wrong GUID"),
        Err(e) => e,
    };
    let text = e.to_string();
    assert!(text.contains(&fmu_path.display().to_string()), "{text}");
    assert!(
        text.contains("fmi2Instantiate of instance \"guid_check\" returned NULL"),
        "{text}"
    );
    assert!(
        text.contains("GUID {00000000-0000-0000-0000-000000000000} does not match"),
        "{text}"
    );
    assert_eq!(e.log().len(), 1);
}

#[test]
fn info_describes_every_variable() {
    let (md, platforms) = Fmu::read_model_description(feedthrough_fmu()).unwrap();
    assert_eq!(platforms, ["linux64"]);
    let text = harness::info::describe(&md, &platforms);
    assert!(
        text.contains("Model name                Feedthrough"),
        "{text}"
    );
    assert!(text.contains("Capabilities              canHandleVariableCommunicationStepSize, canNotUseMemoryManagementFunctions, canGetAndSetFMUstate, canSerializeFMUstate"), "{text}");
    assert!(
        text.contains("startTime 0, stopTime 2, tolerance -, stepSize 0.1"),
        "{text}"
    );
    let row = text
        .lines()
        .find(|l| l.starts_with("Boolean_input"))
        .unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(
        &cells[..6],
        [
            "Boolean_input",
            "9",
            "Boolean",
            "input",
            "discrete",
            "false"
        ]
    );
    assert_eq!(
        text.lines()
            .filter(|l| l.contains("  Real  ")
                || l.contains("  Integer  ")
                || l.contains("  Boolean  "))
            .count(),
        11
    );
}
