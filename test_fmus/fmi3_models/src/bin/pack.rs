//! `pack_fmi3_test_fmus [DIR]`: build the library and write `Feedthrough3.fmu`,
//! `Dahlquist3.fmu` and `Stair3.fmu` into DIR (default `<target>/fmu/`), each with
//! `documentation/` (the licences of what its library holds, as every FMU we pack).

use std::path::PathBuf;
use std::process::ExitCode;

use fmi3_test_fmus::models::MODELS;
use fmi3_test_fmus::pack::{build_release_library, pack, target_dir, workspace};
use fmi_export::package::{add_documentation, publish};

fn main() -> ExitCode {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| target_dir().join("fmu"), PathBuf::from);
    let library = match build_release_library() {
        Ok(l) => l,
        Err(e) => {
            eprintln!("pack_fmi3_test_fmus: {e}");
            return ExitCode::FAILURE;
        }
    };
    for model in MODELS {
        let out = dir.join(format!("{}.fmu", model.id));
        let packed = publish(&out, |tmp| {
            pack(model, &library, tmp, None).map_err(|e| format!("{}: {e}", out.display()))?;
            add_documentation(&workspace(), tmp, "fmi3_test_fmus").map_err(String::from)
        });
        if let Err(e) = packed {
            eprintln!("pack_fmi3_test_fmus: {e}");
            return ExitCode::FAILURE;
        }
        println!("{}", out.display());
    }
    ExitCode::SUCCESS
}
