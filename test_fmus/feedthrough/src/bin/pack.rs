//! `pack_feedthrough [--out FILE] [--guid GUID] [--faults FILE]`: build the release cdylib and
//! write the FMU (default `target/fmu/Feedthrough.fmu`, `$CARGO_TARGET_DIR/fmu/` when set).
//! `--guid` and `--faults` make broken variants (see `feedthrough_fmu::faults`).

use std::path::PathBuf;
use std::process::ExitCode;

use feedthrough_fmu::pack::{build_release_library, default_fmu_path, pack, PackOptions};

fn usage() -> ExitCode {
    eprintln!("usage: pack_feedthrough [--out FILE] [--guid GUID] [--faults FILE]");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let mut out = default_fmu_path();
    let mut options = PackOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let Some(value) = args.next() else {
            return usage();
        };
        match arg.as_str() {
            "--out" => out = PathBuf::from(value),
            "--guid" => options.guid = Some(value),
            "--faults" => match std::fs::read_to_string(&value) {
                Ok(text) => options.faults = Some(text),
                Err(e) => {
                    eprintln!("pack_feedthrough: {value}: {e}");
                    return ExitCode::FAILURE;
                }
            },
            _ => return usage(),
        }
    }
    let result = build_release_library().and_then(|library| {
        fmi_export::package::publish(&out, |tmp| {
            pack(&library, tmp, &options).map_err(|e| format!("{}: {e}", out.display()))?;
            let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
            fmi_export::package::add_documentation(&workspace, tmp, "feedthrough_fmu")
                .map_err(String::from)
        })
        .map_err(std::io::Error::other)
    });
    match result {
        Ok(()) => {
            println!("{}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pack_feedthrough: {e}");
            ExitCode::FAILURE
        }
    }
}
