//! Build and pack the formation controller FMU.
//!
//! ```sh
//! cargo run --release -p controller_fmu --bin pack [-- --out PATH --max-vehicles N --fmi-version 2|3]
//! ```
//!
//! Cargo does not build a package's cdylib for `cargo run --bin` (docs/design.md), so this runs
//! `$CARGO build --release -p controller_fmu --lib` itself, into the target directory this
//! binary was built in, takes `release/libcontroller_fmu.so` from there, generates
//! `modelDescription.xml` from the same variable table the library uses, and zips the FMU.
//! Default output: `<target dir>/fmu/FormationController.fmu` (`--fmi-version 3`:
//! `FormationController3.fmu`), where the target directory is `$CARGO_TARGET_DIR` when set,
//! else `<workspace>/target`. Both versions pack the same library, which exports the fmi2
//! and the fmi3 functions.
use anyhow::{anyhow, Context as _};
use clap::Parser;
use controller_fmu::fmi2::{write_fmu, VariableTable, DEFAULT_MAX_VEHICLES, MODEL_IDENTIFIER};
use controller_fmu::fmi3::{write_fmu3, FMU_FILE_STEM};
use fmi_export::package::{add_documentation, build_library, publish, target_dir, workspace_root};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    about = "Build the controller library and pack it as an FMI 2.0 or FMI 3.0 co-simulation FMU"
)]
struct Args {
    /// Output .fmu path [default: <target dir>/fmu/FormationController.fmu]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Largest group the FMU serves, the vehicle itself included (M = N - 1 neighbour slots)
    #[arg(long, default_value_t = DEFAULT_MAX_VEHICLES)]
    max_vehicles: usize,
    /// The FMI version of the FMU: 2 (FormationController.fmu) or 3 (FormationController3.fmu)
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    fmi_version: u8,
}

fn run(args: Args) -> anyhow::Result<PathBuf> {
    // Refuse a bad size before spending a build on it.
    VariableTable::new(args.max_vehicles)
        .map_err(|e| anyhow!(e))
        .context("--max-vehicles")?;
    let root = workspace_root(Path::new(env!("CARGO_MANIFEST_DIR")));
    let target = target_dir(&root);
    let library = build_library(&root, &target, "controller_fmu", "controller_fmu")
        .map_err(|e| anyhow!(e))?;
    let bytes = std::fs::read(&library).with_context(|| library.display().to_string())?;
    let stem = if args.fmi_version == 3 {
        FMU_FILE_STEM
    } else {
        MODEL_IDENTIFIER
    };
    let out = args
        .out
        .unwrap_or_else(|| target.join("fmu").join(format!("{stem}.fmu")));
    publish(&out, |tmp| -> anyhow::Result<()> {
        if args.fmi_version == 3 {
            write_fmu3(tmp, &bytes, args.max_vehicles)?;
        } else {
            write_fmu(tmp, &bytes, args.max_vehicles)?;
        }
        Ok(add_documentation(&root, tmp, "controller_fmu")?)
    })?;
    Ok(std::path::absolute(&out).unwrap_or(out))
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pack: {e:#}");
            ExitCode::FAILURE
        }
    }
}
