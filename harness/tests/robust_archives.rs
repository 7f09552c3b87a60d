//! Broken FMU archives a user meets in practice, beyond those of `importer_open.rs`: each
//! error names the file and says what is wrong, precisely enough to fix it.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;
mod robust_support;

use harness::fmu::Fmu;
use importer_support::{feedthrough_fmu, open_err, scratch, with_model_description};
use robust_support::fixtures;

#[test]
fn an_empty_file_is_named_empty() {
    let dir = tempfile::tempdir().unwrap();
    let path = fixtures::empty(dir.path());
    let e = open_err(&path);
    assert!(
        e.ends_with("not an FMU: the file is empty (0 bytes)"),
        "{e}"
    );
    let e = Fmu::read_model_description(&path)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("the file is empty"), "{e}");
}

#[test]
fn a_truncated_archive_is_named_truncated() {
    let dir = tempfile::tempdir().unwrap();
    // Cut in the middle, and just before the end (the end of central directory record is
    // the last 22 bytes of an archive without comment).
    for (name, keep) in [
        ("half.fmu", &(|n: usize| n / 2) as &dyn Fn(usize) -> usize),
        ("almost.fmu", &|n: usize| n - 10),
    ] {
        let path = fixtures::truncated(dir.path(), name, keep);
        let e = open_err(&path);
        let length = std::fs::metadata(&path).unwrap().len();
        assert!(
            e.contains(&format!(
                "the zip archive is truncated or damaged ({length} bytes;"
            )),
            "{e}"
        );
    }
}

#[test]
fn a_directory_is_not_an_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let e = open_err(dir.path());
    assert!(e.contains("it is a directory; give the .fmu file"), "{e}");
}

#[test]
fn a_damaged_entry_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let e = open_err(&fixtures::damaged_library_entry(dir.path()));
    assert!(
        e.contains("cannot unpack binaries/linux64/Feedthrough.so: "),
        "{e}"
    );
}

#[test]
fn aliases_may_hold_one_settable_variable_and_one_start_value() {
    let dir = tempfile::tempdir().unwrap();
    // A parameter and an input sharing a value reference: lines 28 and 32 of the XML.
    let e = open_err(&fixtures::settable_aliases(dir.path()));
    assert!(
        e.contains("line 32: <ScalarVariable>: variable \"Float64_continuous_input\": valueReference 3 is also that of the Real \"Float64_tunable_parameter\" on line 28, which makes them aliases of one value, but both are set by the master (parameter and input)"),
        "{e}"
    );
    // Two inputs.
    let path = with_model_description(
        feedthrough_fmu(),
        &dir.path().join("two_inputs.fmu"),
        |xml| {
            xml.replacen(
                "name=\"Float64_discrete_input\" valueReference=\"5\"",
                "name=\"Float64_discrete_input\" valueReference=\"3\"",
                1,
            )
        },
    );
    assert!(open_err(&path).contains("(input and input)"));
    // Different start values: the continuous output made a local alias of the input
    // (start 0) with start 1.
    let path = with_model_description(feedthrough_fmu(), &dir.path().join("starts.fmu"), |xml| {
        xml.replacen(
            "name=\"Float64_continuous_output\" valueReference=\"4\" causality=\"output\" variability=\"continuous\"",
            "name=\"Float64_continuous_output\" valueReference=\"3\" causality=\"local\" variability=\"continuous\" initial=\"exact\"",
            1,
        )
        .replacen("<Real/>", "<Real start=\"1\"/>", 1)
    });
    let e = open_err(&path);
    assert!(e.contains("their start values differ (0 and 1)"), "{e}");

    // Legal aliases open: two outputs of one value; and an Integer sharing a Real's number
    // (another base type: another value).
    let path = with_model_description(feedthrough_fmu(), &dir.path().join("outputs.fmu"), |xml| {
        xml.replacen(
            "name=\"Float64_discrete_output\" valueReference=\"6\"",
            "name=\"Float64_discrete_output\" valueReference=\"4\"",
            1,
        )
    });
    let fmu = Fmu::open(&path).unwrap();
    assert_eq!(
        fmu.model_description()
            .variable("Float64_discrete_output")
            .unwrap()
            .value_reference,
        4
    );
    let path = with_model_description(feedthrough_fmu(), &dir.path().join("types.fmu"), |xml| {
        xml.replacen(
            "name=\"Int32_input\" valueReference=\"7\"",
            "name=\"Int32_input\" valueReference=\"3\"",
            1,
        )
    });
    Fmu::open(&path).unwrap();
}

#[test]
fn model_structure_must_reference_existing_outputs() {
    let dir = tempfile::tempdir().unwrap();
    // <Unknown index="40"/> is on line 78 (Outputs' fifth entry).
    let e = open_err(&fixtures::structure_beyond_variables(dir.path()));
    assert!(
        e.contains("modelDescription.xml: line 78: <Unknown>: index 40 is not one of the 12 ScalarVariables (they count from 1)"),
        "{e}"
    );
    let e = open_err(&fixtures::structure_lists_an_input(dir.path()));
    assert!(
        e.contains("line 74: <Unknown>: Outputs lists index 3 (variable \"Float64_continuous_input\" on line 32), which is not an output (causality=\"input\")"),
        "{e}"
    );
    let path = with_model_description(feedthrough_fmu(), &dir.path().join("deps.fmu"), |xml| {
        xml.replacen(
            "<Unknown index=\"4\"/>",
            "<Unknown index=\"4\" dependencies=\"3 99\"/>",
            1,
        )
    });
    let e = open_err(&path);
    assert!(
        e.contains("index 99 is not one of the 12 ScalarVariables (they count from 1) (in dependencies \"3 99\")"),
        "{e}"
    );
    let path = with_model_description(feedthrough_fmu(), &dir.path().join("derivs.fmu"), |xml| {
        xml.replacen(
            "<InitialUnknowns>",
            "<Derivatives><Unknown index=\"4\"/></Derivatives><InitialUnknowns>",
            1,
        )
    });
    let e = open_err(&path);
    assert!(
        e.contains("Derivatives lists index 4 (variable \"Float64_continuous_output\" on line 36), which has no derivative attribute"),
        "{e}"
    );
}

#[test]
fn an_integer_start_with_a_decimal_point_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = open_err(&fixtures::integer_start_with_a_point(dir.path()));
    assert!(
        e.contains("line 48: <ScalarVariable>: variable \"Int32_input\": start \"1.0\" is not a 32-bit integer"),
        "{e}"
    );
}

/// Line and column (1-based, in characters) of the first "A Boolean input" in the XML.
fn position_of_the_description() -> (usize, usize) {
    let (md, _) = Fmu::read_model_description(feedthrough_fmu()).unwrap();
    let line = md.variable("Boolean_input").unwrap().line as usize;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(feedthrough_fmu()).unwrap()).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml)
        .unwrap();
    let text = xml.lines().nth(line - 1).unwrap();
    (line, text.find("A Boolean input").unwrap() + 1)
}

#[test]
fn xml_that_is_not_utf8_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let (line, column) = position_of_the_description();
    let path = fixtures::latin1(dir.path(), false);
    let expected = format!(
        "modelDescription.xml: it is not UTF-8: byte 0xE9 at line {line}, column {column} is not valid UTF-8; FMI 2.0 requires UTF-8"
    );
    let e = open_err(&path);
    assert!(e.ends_with(&expected), "{e}");
    // `harness info` reads it the same way.
    let e = Fmu::read_model_description(&path)
        .err()
        .unwrap()
        .to_string();
    assert!(e.ends_with(&expected), "{e}");
    // A declared Latin-1 encoding is named: FMI 2.0 still wants UTF-8.
    let e = open_err(&fixtures::latin1(dir.path(), true));
    assert!(
        e.contains("it is not UTF-8 (its XML declaration says encoding=\"ISO-8859-1\"): byte 0xE9"),
        "{e}"
    );
    let e = open_err(&fixtures::utf16(dir.path()));
    assert!(
        e.contains(
            "it is UTF-16 (it starts with a UTF-16 byte order mark); FMI 2.0 requires UTF-8"
        ),
        "{e}"
    );
}

#[test]
fn a_utf8_byte_order_mark_is_accepted() {
    let path = importer_support::with_model_description_bytes(
        feedthrough_fmu(),
        &scratch().join("bom.fmu"),
        |xml| [&[0xEF, 0xBB, 0xBF][..], xml.as_bytes()].concat(),
    );
    let fmu = Fmu::open(&path).unwrap();
    assert_eq!(fmu.model_description().model_name, "Feedthrough");
    assert_eq!(
        fmu.model_description()
            .variable("Boolean_input")
            .unwrap()
            .line,
        56,
        "lines still count from the declaration"
    );
}

#[test]
fn a_binary_the_loader_refuses_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = "binaries/linux64/Feedthrough.so: cannot load it: ";
    let e = open_err(&fixtures::not_elf(dir.path()));
    assert!(e.contains(prefix), "{e}");
    assert!(
        e.ends_with(
            "(the file is not an ELF file at all; binaries/linux64 needs an ELF shared object)"
        ),
        "{e}"
    );
    let e = open_err(&fixtures::elf32(dir.path()));
    assert!(
        e.contains(prefix) && e.ends_with("(it is a 32-bit ELF; this harness is 64-bit)"),
        "{e}"
    );
    let e = open_err(&fixtures::object_file(dir.path()));
    assert!(
        e.contains(prefix)
            && e.ends_with("(it is a relocatable object file (.o), not a shared object)"),
        "{e}"
    );
    let windows = robust_support::with_library(
        feedthrough_fmu(),
        &dir.path().join("dll.fmu"),
        "Feedthrough.so",
        b"MZ\x90\x00\x03\x00\x00\x00\x04\x00\x00\x00\xff\xff\x00\x00",
    );
    assert!(open_err(&windows).contains("(the file is a Windows DLL;"));
    // A dependency the FMU does not ship: the loader's message names it; the header is fine.
    let e = open_err(&fixtures::missing_dependency(dir.path()));
    assert!(
        e.contains(prefix)
            && e.contains("libharness_missing_dep.so: cannot open shared object file"),
        "{e}"
    );
    assert!(
        e.ends_with("No such file or directory"),
        "no header remark: {e}"
    );
}

#[test]
fn a_library_not_named_after_the_model_identifier_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    let e = open_err(&fixtures::wrong_library_name(dir.path()));
    assert!(
        e.contains("binaries/linux64/Feedthrough.so: there is no such file in the FMU, but binaries/linux64 has Other.so: the modelIdentifier \"Feedthrough\" of <CoSimulation> in modelDescription.xml must be the library's file name without .so"),
        "{e}"
    );
}
