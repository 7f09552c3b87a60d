//! Backends from a scenario: the plant, the controllers (native or FMU), and the default
//! FMU built on demand.

use std::path::{Path, PathBuf};
use std::process::Command;

use controller_fmu::control::Params;

use super::backend::{ControllerBank, Plant};
use super::execute::{default_out_dir, run_with, vehicle_params, RunError, RunReport};
use super::native::NativeBank;
use super::particle::ParticlePlant;
use crate::scenario::{default_fmu_path, Backend, PlantConfig, Scenario};

/// How to run a scenario, beyond the scenario itself.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Default `out/<scenario name>/`.
    pub out_dir: Option<PathBuf>,
    /// Override the scenario's controller backend.
    pub backend: Option<Backend>,
    /// Override the scenario's FMU.
    pub fmu: Option<PathBuf>,
    /// A progress bar on a terminal for runs longer than a second.
    pub progress: bool,
    /// Build and pack the default FMU when it is missing.
    pub build_missing_fmu: bool,
}

/// Build the backends and fly `scenario`.
pub fn run_scenario(scenario: &Scenario, options: &RunOptions) -> Result<RunReport, RunError> {
    let params = vehicle_params(scenario)?;
    let backend = options.backend.unwrap_or(scenario.controller.backend);
    let fmu_path = options
        .fmu
        .clone()
        .unwrap_or_else(|| scenario.controller.fmu.clone());
    if backend == Backend::Fmu && options.build_missing_fmu {
        ensure_default_fmu(&fmu_path)?;
    }
    let mut controllers = build_controllers(scenario, &params, backend, &fmu_path)?;
    let mut plant = build_plant(scenario, &params)?;
    let out_dir = options
        .out_dir
        .clone()
        .unwrap_or_else(|| default_out_dir(scenario));
    let fmu_used = (backend == Backend::Fmu).then_some(fmu_path.as_path());
    run_with(
        scenario,
        &params,
        plant.as_mut(),
        controllers.as_mut(),
        fmu_used,
        &out_dir,
        options.progress,
    )
}

/// Neighbour slots each vehicle needs: the other controlled vehicles and the virtual ones.
pub fn neighbour_slots(scenario: &Scenario) -> usize {
    scenario.vehicles() - 1 + scenario.virtual_vehicles.len()
}

/// The controllers of every vehicle: linked in (`Native`) or the FMU at `fmu` (`Fmu`).
pub fn build_controllers(
    scenario: &Scenario,
    params: &[Params],
    backend: Backend,
    fmu: &Path,
) -> Result<Box<dyn ControllerBank>, RunError> {
    Ok(match backend {
        Backend::Native => Box::new(
            NativeBank::new(params.to_vec(), neighbour_slots(scenario))
                .map_err(|e| RunError::setup(e.to_string()))?,
        ),
        Backend::Fmu => Box::new(super::fmu_bank::FmuBank::new(fmu, scenario)?),
    })
}

/// The plant the scenario names.
pub fn build_plant(scenario: &Scenario, params: &[Params]) -> Result<Box<dyn Plant>, RunError> {
    match &scenario.plant {
        PlantConfig::Particle { order, speed } => Ok(Box::new(ParticlePlant::new(
            *order, *speed, scenario, params,
        ))),
        PlantConfig::Submarine { .. } => Ok(Box::new(super::submarine::SubmarinePlant::new(
            scenario, params,
        )?)),
    }
}

/// When `path` is the default FMU and it is missing, build and pack it with
/// `$CARGO run --release -p controller_fmu --bin pack`, from the project root (the README's
/// first command must work on a fresh clone, from any directory of it). Any other missing
/// FMU is the user's to supply.
pub fn ensure_default_fmu(path: &Path) -> Result<(), RunError> {
    ensure_packed(
        path,
        &default_fmu_path(),
        "controller_fmu",
        "pack",
        "the controller FMU",
        "--fmu",
    )
}

/// When `path` is `default` and missing, pack it with `$CARGO run --release -p PACKAGE
/// --bin BIN -- --out PATH` from the project root; `what` names it in messages, `option` is
/// the command-line option that names another one.
pub fn ensure_packed(
    path: &Path,
    default: &Path,
    package: &str,
    bin: &str,
    what: &str,
    option: &str,
) -> Result<(), RunError> {
    if path.exists() || path != default {
        return Ok(());
    }
    pack_missing(path, package, bin)
        .map_err(|e| RunError::setup(format!("{what}: {e}; or pass {option} PATH")))
}

/// Why a missing FMU could not be packed on demand.
#[derive(Debug, thiserror::Error)]
pub enum PackMissingError {
    /// The pack command did not start.
    #[error("{} is missing and `{how}` could not start ({error}); run it in the project, or pass the FMU's path", fmu.display())]
    Start {
        /// The FMU asked for.
        fmu: std::path::PathBuf,
        /// The command.
        how: String,
        /// Why it did not start.
        error: std::io::Error,
    },
    /// The pack command failed or wrote no FMU.
    #[error("{} is missing and `{how}` did not make it ({status}); run that in the project, or pass the FMU's path", fmu.display())]
    Failed {
        /// The FMU asked for.
        fmu: std::path::PathBuf,
        /// The command.
        how: String,
        /// How it ended.
        status: std::process::ExitStatus,
    },
}

/// Pack the FMU of `package` with its pack binary `bin` into `path` (which is missing):
/// `$CARGO run --release -p PACKAGE --bin BIN -- --out PATH`, run from the project root,
/// saying so on stderr. The error says what to run by hand.
pub fn pack_missing(path: &Path, package: &str, bin: &str) -> Result<(), PackMissingError> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let root = crate::scenario::project_root();
    let how = format!("cargo run --release -p {package} --bin {bin}");
    eprintln!(
        "harness: {} is missing; building it with `{how}` in {}",
        path.display(),
        root.display()
    );
    let status = Command::new(&cargo)
        .current_dir(&root)
        .args([
            "run",
            "--release",
            "-p",
            package,
            "--bin",
            bin,
            "--",
            "--out",
        ])
        .arg(path)
        .status()
        .map_err(|error| PackMissingError::Start {
            fmu: path.to_owned(),
            how: how.clone(),
            error,
        })?;
    if !status.success() || !path.exists() {
        return Err(PackMissingError::Failed {
            fmu: path.to_owned(),
            how,
            status,
        });
    }
    Ok(())
}
