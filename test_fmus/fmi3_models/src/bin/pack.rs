//! `pack_fmi3_test_fmus [DIR]`: build the library and write `Feedthrough3.fmu`,
//! `Dahlquist3.fmu` and `Stair3.fmu` into DIR (default `<target>/fmu/`).

use std::path::PathBuf;
use std::process::ExitCode;

use fmi3_test_fmus::models::MODELS;
use fmi3_test_fmus::pack::{build_release_library, pack, target_dir};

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
        if let Err(e) = pack(model, &library, &out, None) {
            eprintln!("pack_fmi3_test_fmus: {e}");
            return ExitCode::FAILURE;
        }
        println!("{}", out.display());
    }
    ExitCode::SUCCESS
}
