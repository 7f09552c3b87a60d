//! `pack_reference_fmus [DIR]`: write the FMI 3.0 Reference FMUs built from `c/` (by this
//! package's build script) as `Feedthrough.fmu`, `VanDerPol.fmu`, `BouncingBall.fmu`,
//! `Dahlquist.fmu` and `Stair.fmu` into DIR (default `<target>/fmu/reference/`): each the
//! model's `FMI3.xml` as `modelDescription.xml` and its library as
//! `binaries/x86_64-linux/<Model>.so`, the layout of the Reference FMUs' own build.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi_export::package::{target_dir, workspace_root, write_archive};

/// One model: its identifier, its model description and the library the build script made.
macro_rules! model {
    ($name:literal) => {
        (
            $name,
            include_str!(concat!("../../c/", $name, "/FMI3.xml")),
            include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".so")).as_slice(),
        )
    };
}

const MODELS: [(&str, &str, &[u8]); 5] = [
    model!("Feedthrough"),
    model!("VanDerPol"),
    model!("BouncingBall"),
    model!("Dahlquist"),
    model!("Stair"),
];

fn main() -> ExitCode {
    let dir = std::env::args().nth(1).map_or_else(
        || {
            let workspace = workspace_root(Path::new(env!("CARGO_MANIFEST_DIR")));
            target_dir(&workspace).join("fmu/reference")
        },
        PathBuf::from,
    );
    for (name, xml, library) in MODELS {
        let out = dir.join(format!("{name}.fmu"));
        let library_path = format!("binaries/x86_64-linux/{name}.so");
        if let Err(e) = write_archive(&out, xml, &library_path, library, &[]) {
            eprintln!("pack_reference_fmus: {e}");
            return ExitCode::FAILURE;
        }
        println!("{}", out.display());
    }
    ExitCode::SUCCESS
}
