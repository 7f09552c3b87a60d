//! Build and pack the fleet FMU.
//!
//! ```sh
//! cargo run --release -p plant_fmu --bin pack_fleet [-- --out PATH --max-vehicles N --vehicle FILE]
//! ```
//!
//! Builds the `plant_fmu` cdylib into the target directory this binary was built in, and
//! writes `<target dir>/fmu/SubmarineFleet.fmu` (`$CARGO_TARGET_DIR` when set, else
//! `<workspace>/target`).
use anyhow::{anyhow, Context as _};
use clap::Parser;
use fmi_export::package::{add_documentation, build_library, publish, target_dir, workspace_root};
use plant_fmu::config::FleetConfig;
use plant_fmu::variables::{fleet_table, DEFAULT_MAX_VEHICLES, MODEL_IDENTIFIER};
use plant_fmu::vehicle_file::VehicleFile;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(about = "Build the fleet library and pack it as an FMI 2.0 co-simulation FMU")]
struct Args {
    /// Output .fmu path [default: <target dir>/fmu/SubmarineFleet.fmu]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Largest fleet the FMU flies
    #[arg(long, default_value_t = DEFAULT_MAX_VEHICLES)]
    max_vehicles: usize,
    /// The vehicle file whose numbers are the start values [default: models/albacore.toml]
    #[arg(long)]
    vehicle: Option<PathBuf>,
}

fn run(args: Args) -> anyhow::Result<PathBuf> {
    let root = workspace_root(Path::new(env!("CARGO_MANIFEST_DIR")));
    let vehicle_path = args
        .vehicle
        .unwrap_or_else(|| root.join("models").join("albacore.toml"));
    let text = std::fs::read_to_string(&vehicle_path)
        .with_context(|| format!("--vehicle {}", vehicle_path.display()))?;
    // Named as the instance will name it, so the descriptions (and the GUID) agree.
    let vehicle = VehicleFile::parse(&text, "vehicle.toml")
        .with_context(|| format!("--vehicle {}", vehicle_path.display()))?;
    let config = FleetConfig {
        max_vehicles: args.max_vehicles,
        vehicle,
    };
    // Refuse a bad size before spending a build on it.
    fleet_table(config.max_vehicles, &config.vehicle).context("--max-vehicles")?;
    let target = target_dir(&root);
    let library =
        build_library(&root, &target, "plant_fmu", "plant_fmu").map_err(|e| anyhow!(e))?;
    let bytes = std::fs::read(&library).with_context(|| library.display().to_string())?;
    let out = args
        .out
        .unwrap_or_else(|| target.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu")));
    publish(&out, |tmp| -> anyhow::Result<()> {
        plant_fmu::package::write_fmu(tmp, &bytes, &config, &text)?;
        Ok(add_documentation(&root, tmp, "plant_fmu")?)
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
