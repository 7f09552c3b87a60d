//! Compiles each Reference FMU's C sources (`c/<Model>/model.c` with the FMI 3.0 frame
//! `c/src/fmi3Functions.c` and `c/src/cosimulation.c`) into `$OUT_DIR/<Model>.so`, as the
//! Reference FMUs' CMakeLists.txt does: `FMI_VERSION=3`, `DISABLE_PREFIX`, the include
//! directory and the model's own (for its `config.h`). The C compiler is the one the `cc`
//! crate finds (`$CC`, else `cc`).

use std::path::Path;

/// The models built, by their `MODEL_IDENTIFIER`.
const MODELS: [&str; 5] = [
    "Feedthrough",
    "VanDerPol",
    "BouncingBall",
    "Dahlquist",
    "Stair",
];

fn main() -> Result<(), String> {
    let c = Path::new(env!("CARGO_MANIFEST_DIR")).join("c");
    println!("cargo:rerun-if-changed={}", c.display());
    println!("cargo:rerun-if-changed=build.rs");
    let out = std::env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?;
    let compiler = cc::Build::new()
        .opt_level(2)
        .pic(true)
        .warnings(false)
        .cargo_metadata(false)
        .get_compiler();
    for model in MODELS {
        let library = Path::new(&out).join(format!("{model}.so"));
        let mut command = compiler.to_command();
        command
            .args(["-shared", "-DFMI_VERSION=3", "-DDISABLE_PREFIX"])
            .arg("-I")
            .arg(c.join("include"))
            .arg("-I")
            .arg(c.join(model))
            .arg(c.join(model).join("model.c"))
            .arg(c.join("src/fmi3Functions.c"))
            .arg(c.join("src/cosimulation.c"))
            .arg("-o")
            .arg(&library)
            .arg("-lm");
        let status = command
            .status()
            .map_err(|e| format!("cannot run the C compiler {command:?}: {e}"))?;
        if !status.success() {
            return Err(format!("{command:?} failed ({status}) building {model}"));
        }
    }
    Ok(())
}
