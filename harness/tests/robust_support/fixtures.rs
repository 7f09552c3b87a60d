//! Broken FMUs, each built from the Feedthrough FMU by the test that uses it, with the
//! problem its error must name.

use std::path::{Path, PathBuf};

use super::{all_fmi2_symbols_c, compile_c, library_of, with_library};
use crate::importer_support::{
    feedthrough_fmu, pack_variant, rezip, with_model_description, with_model_description_bytes,
};

/// One broken FMU.
pub struct Broken {
    pub name: &'static str,
    pub path: PathBuf,
    /// Text the error must contain (besides the file's path).
    pub problem: String,
    /// Whether `harness info` (which reads only modelDescription.xml) fails too.
    pub info_fails: bool,
    /// Whether `harness simulate` writes a partial result before failing.
    pub partial_result: bool,
}

fn broken(name: &'static str, path: PathBuf, problem: &str, info_fails: bool) -> Broken {
    Broken {
        name,
        path,
        problem: problem.to_owned(),
        info_fails,
        partial_result: false,
    }
}

fn edit_md(dir: &Path, name: &str, f: impl Fn(&str) -> String) -> PathBuf {
    with_model_description(feedthrough_fmu(), &dir.join(name), f)
}

pub fn empty(dir: &Path) -> PathBuf {
    let path = dir.join("empty.fmu");
    std::fs::write(&path, b"").unwrap();
    path
}

/// The first `keep` bytes of the Feedthrough FMU.
pub fn truncated(dir: &Path, name: &str, keep: impl Fn(usize) -> usize) -> PathBuf {
    let bytes = std::fs::read(feedthrough_fmu()).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, &bytes[..keep(bytes.len())]).unwrap();
    path
}

/// The FMU with a few bytes in the middle of the library's compressed data flipped.
pub fn damaged_library_entry(dir: &Path) -> PathBuf {
    let src = feedthrough_fmu();
    let (start, size) = {
        let mut zip = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
        let entry = zip.by_name("binaries/linux64/Feedthrough.so").unwrap();
        (
            entry.data_start() as usize,
            entry.compressed_size() as usize,
        )
    };
    let mut bytes = std::fs::read(src).unwrap();
    for b in &mut bytes[start + size / 2..start + size / 2 + 16] {
        *b = !*b;
    }
    let path = dir.join("damaged_entry.fmu");
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Float64_tunable_parameter given the value reference of Float64_continuous_input: a
/// parameter and an input of one alias set.
pub fn settable_aliases(dir: &Path) -> PathBuf {
    edit_md(dir, "settable_aliases.fmu", |xml| {
        xml.replacen(
            "name=\"Float64_tunable_parameter\" valueReference=\"2\"",
            "name=\"Float64_tunable_parameter\" valueReference=\"3\"",
            1,
        )
    })
}

/// ModelStructure/Outputs referencing the 40th of 12 variables.
pub fn structure_beyond_variables(dir: &Path) -> PathBuf {
    edit_md(dir, "structure_beyond.fmu", |xml| {
        xml.replacen("<Unknown index=\"11\"/>", "<Unknown index=\"40\"/>", 1)
    })
}

/// ModelStructure/Outputs listing the input Float64_continuous_input (index 3).
pub fn structure_lists_an_input(dir: &Path) -> PathBuf {
    edit_md(dir, "structure_input.fmu", |xml| {
        xml.replacen("<Unknown index=\"4\"/>", "<Unknown index=\"3\"/>", 1)
    })
}

/// `<Integer start="1.0"/>` for Int32_input.
pub fn integer_start_with_a_point(dir: &Path) -> PathBuf {
    edit_md(dir, "integer_start.fmu", |xml| {
        xml.replacen("<Integer start=\"0\"/>", "<Integer start=\"1.0\"/>", 1)
    })
}

/// The description of Boolean_input with a Latin-1 "é" (byte 0xE9) for its first letter.
pub fn latin1(dir: &Path, declare: bool) -> PathBuf {
    with_model_description_bytes(
        feedthrough_fmu(),
        &dir.join(if declare {
            "latin1_declared.fmu"
        } else {
            "latin1.fmu"
        }),
        |xml| {
            let xml = if declare {
                xml.replacen("encoding=\"UTF-8\"", "encoding=\"ISO-8859-1\"", 1)
            } else {
                xml.to_owned()
            };
            let at = xml.find("A Boolean input").unwrap();
            let mut bytes = xml.into_bytes();
            bytes[at] = 0xE9;
            bytes
        },
    )
}

/// The model description in UTF-16 LE with its byte order mark.
pub fn utf16(dir: &Path) -> PathBuf {
    with_model_description_bytes(feedthrough_fmu(), &dir.join("utf16.fmu"), |xml| {
        let mut bytes = vec![0xFF, 0xFE];
        bytes.extend(xml.encode_utf16().flat_map(u16::to_le_bytes));
        bytes
    })
}

/// The library replaced by text.
pub fn not_elf(dir: &Path) -> PathBuf {
    with_library(
        feedthrough_fmu(),
        &dir.join("not_elf.fmu"),
        "Feedthrough.so",
        b"#!/bin/sh\necho this is not a library\n",
    )
}

/// The library with its ELF class byte saying 32-bit.
pub fn elf32(dir: &Path) -> PathBuf {
    let mut library = library_of(feedthrough_fmu());
    library[4] = 1;
    with_library(
        feedthrough_fmu(),
        &dir.join("elf32.fmu"),
        "Feedthrough.so",
        &library,
    )
}

/// The fmi2 functions compiled to a relocatable object (`cc -c`), not linked.
pub fn object_file(dir: &Path) -> PathBuf {
    let build = tempfile::tempdir().unwrap();
    let object = compile_c(
        build.path(),
        "fmi2.o",
        &all_fmi2_symbols_c(),
        &["-c", "-fPIC"],
    );
    with_library(
        feedthrough_fmu(),
        &dir.join("object_file.fmu"),
        "Feedthrough.so",
        &object,
    )
}

/// A library with every fmi2 function that needs `libharness_missing_dep.so`, not shipped.
pub fn missing_dependency(dir: &Path) -> PathBuf {
    let build = tempfile::tempdir().unwrap();
    compile_c(
        build.path(),
        "libharness_missing_dep.so",
        "int harness_missing_dep(void) { return 0; }\n",
        &["-shared", "-fPIC"],
    );
    let source = format!(
        "int harness_missing_dep(void);\nint use_it(void) {{ return harness_missing_dep(); }}\n{}",
        all_fmi2_symbols_c()
    );
    let dir_arg = format!("-L{}", build.path().display());
    let library = compile_c(
        build.path(),
        "Feedthrough.so",
        &source,
        &[
            "-shared",
            "-fPIC",
            &dir_arg,
            "-Wl,--no-as-needed",
            "-lharness_missing_dep",
        ],
    );
    with_library(
        feedthrough_fmu(),
        &dir.join("missing_dependency.fmu"),
        "Feedthrough.so",
        &library,
    )
}

/// The library stored as `Other.so` while modelIdentifier says `Feedthrough`.
pub fn wrong_library_name(dir: &Path) -> PathBuf {
    let library = library_of(feedthrough_fmu());
    with_library(
        feedthrough_fmu(),
        &dir.join("wrong_library_name.fmu"),
        "Other.so",
        &library,
    )
}

/// Every broken FMU: the misuse cases and those a user meets in practice.
pub fn all(dir: &Path) -> Vec<Broken> {
    let src = feedthrough_fmu();
    let md = |name: &str, f: &dyn Fn(&str) -> String| edit_md(dir, name, f);
    let not_a_zip = dir.join("not_a_zip.fmu");
    std::fs::write(&not_a_zip, "this is not an archive").unwrap();
    let missing_symbol = {
        let build = tempfile::tempdir().unwrap();
        let source: String = fmi::co_simulation_symbols()
            .filter(|n| *n != "fmi2DoStep")
            .map(|name| format!("int {name}(void) {{ return 3; }}\n"))
            .collect();
        let library = compile_c(build.path(), "stub.so", &source, &["-shared", "-fPIC"]);
        with_library(
            src,
            &dir.join("missing_symbol.fmu"),
            "Feedthrough.so",
            &library,
        )
    };
    let copy = |variant: PathBuf, name: &str| {
        let path = dir.join(name);
        std::fs::copy(variant, &path).unwrap();
        path
    };
    let mut error_mid_run = broken(
        "error mid-run",
        copy(
            pack_variant("robust_error.fmu", None, Some("do_step_error_at = 0.35\n")),
            "error_mid_run.fmu",
        ),
        "simulation stopped at t = 0.30000000000000004",
        false,
    );
    error_mid_run.partial_result = true;
    vec![
        // Broken archives and descriptions, one per way an FMU can be unusable.
        broken(
            "not a zip",
            not_a_zip,
            "not an FMU: cannot read it as a zip archive",
            true,
        ),
        broken(
            "zip-slip",
            rezip(
                src,
                &dir.join("zip_slip.fmu"),
                |n, b| Some((n.into(), b)),
                &[("../../../escaped.txt", b"gotcha")],
            ),
            "zip-slip",
            false,
        ),
        broken(
            "zip-slip inside a folder",
            rezip(
                src,
                &dir.join("zip_slip_inside.fmu"),
                |n, b| Some((n.into(), b)),
                &[("resources/../../escaped.txt", b"gotcha")],
            ),
            "zip-slip",
            false,
        ),
        broken(
            "no modelDescription.xml",
            rezip(
                src,
                &dir.join("no_md.fmu"),
                |n, b| (n != "modelDescription.xml").then(|| (n.into(), b)),
                &[],
            ),
            "no modelDescription.xml",
            true,
        ),
        broken(
            "broken XML",
            md("broken_xml.fmu", &|x| {
                x.replacen("</ModelVariables>", "</ModelVariable>", 1)
            }),
            "not well-formed XML",
            true,
        ),
        broken(
            "wrong fmiVersion",
            md("fmi4.fmu", &|x| {
                x.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"4.0\"", 1)
            }),
            "fmiVersion is \"4.0\"; only FMI 2.0",
            true,
        ),
        broken(
            "no CoSimulation",
            md("no_cs.fmu", &|x| {
                x.replacen("<CoSimulation", "<ModelExchange", 1)
            }),
            "no <CoSimulation> element",
            // `harness info` describes a Model Exchange FMU (as fmpy does); simulate refuses it.
            false,
        ),
        broken(
            "missing binary",
            rezip(
                src,
                &dir.join("no_binary.fmu"),
                |n, b| (!n.ends_with(".so")).then(|| (n.into(), b)),
                &[],
            ),
            "binaries/linux64/Feedthrough.so: there is no such file",
            false,
        ),
        broken(
            "missing symbol",
            missing_symbol,
            "does not export fmi2DoStep",
            false,
        ),
        broken(
            "GUID mismatch",
            copy(
                pack_variant(
                    "robust_guid.fmu",
                    Some("{00000000-0000-0000-0000-000000000000}"),
                    None,
                ),
                "guid.fmu",
            ),
            "GUID {00000000-0000-0000-0000-000000000000} does not match",
            false,
        ),
        broken(
            "fmi2Instantiate returns NULL",
            copy(
                pack_variant("robust_null.fmu", None, Some("instantiate = fail\n")),
                "instantiate_null.fmu",
            ),
            "fmi2Instantiate of instance \"Feedthrough\" returned NULL",
            false,
        ),
        error_mid_run,
        // Met in practice.
        broken(
            "empty file",
            empty(dir),
            "the file is empty (0 bytes)",
            true,
        ),
        broken(
            "truncated zip",
            truncated(dir, "truncated.fmu", |n| n / 2),
            "truncated or damaged",
            true,
        ),
        broken(
            "damaged entry",
            damaged_library_entry(dir),
            "cannot unpack binaries/linux64/Feedthrough.so",
            false,
        ),
        broken(
            "duplicate value references",
            settable_aliases(dir),
            "aliases of one value",
            true,
        ),
        broken(
            "ModelStructure beyond the variables",
            structure_beyond_variables(dir),
            "index 40 is not one of the 12 ScalarVariables",
            true,
        ),
        broken(
            "ModelStructure lists an input",
            structure_lists_an_input(dir),
            "which is not an output (causality=\"input\")",
            true,
        ),
        broken(
            "Integer start 1.0",
            integer_start_with_a_point(dir),
            "start \"1.0\" is not a 32-bit integer",
            true,
        ),
        broken(
            "Latin-1 XML",
            latin1(dir, false),
            "is not valid UTF-8",
            true,
        ),
        broken("UTF-16 XML", utf16(dir), "it is UTF-16", true),
        broken(
            "text as library",
            not_elf(dir),
            "not an ELF file at all",
            false,
        ),
        broken("32-bit library", elf32(dir), "it is a 32-bit ELF", false),
        broken(
            "object file as library",
            object_file(dir),
            "relocatable object file",
            false,
        ),
        broken(
            "missing dependency",
            missing_dependency(dir),
            "libharness_missing_dep.so",
            false,
        ),
        broken(
            "library name",
            wrong_library_name(dir),
            "binaries/linux64 has Other.so",
            false,
        ),
    ]
}
