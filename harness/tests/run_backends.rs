//! The `fmu` and `native` controller backends fly identical controllers, and so do the FMI
//! 2.0 and FMI 3.0 controller FMUs: the same scenario
//! gives the same bytes of timeseries.csv. Needs the packed controller FMU (built here when
//! it is missing).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::run::setup::{run_scenario, RunOptions};
use harness::scenario::{Backend, Scenario};

use support::{controller_fmu, workspace};

const SCENARIO: &str = r#"
name = "backends"
plant = "particle"
duration = 30.0
seed = 7
[particle]
order = 2
[vehicles]
count = 4
[vehicles.random]
x = [-6.0, 6.0]
y = [-6.0, 6.0]
[controller]
latency = 1
[controller.parameters]
formation = 1
use_observer = true
observer_integrator = 1
gain_schedule = true
K1 = 10.0
K2 = 100.0
[[controller.override]]
vehicles = [3]
parameters = { Kp = 1.5, observer_kind = 2 }
[[virtual]]
kind = "circle"
center = [0.0, 0.0]
radius = 3.0
speed = 1.0
[rates]
physics_hz = 200
control_hz = 20
mocap_hz = 20
log_hz = 20
"#;

#[test]
fn fmu_and_native_backends_write_identical_bytes() {
    let fmu = controller_fmu();
    let scenario = Scenario::from_toml_str(SCENARIO, Path::new("backends.toml")).unwrap();
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    for (dir, backend) in dirs.iter().zip([Backend::Native, Backend::Fmu]) {
        let options = RunOptions {
            out_dir: Some(dir.path().to_path_buf()),
            backend: Some(backend),
            fmu: Some(fmu.clone()),
            ..RunOptions::default()
        };
        run_scenario(&scenario, &options).unwrap_or_else(|e| panic!("{backend:?}: {e}"));
    }
    let native = std::fs::read(dirs[0].path().join("timeseries.csv")).unwrap();
    let fmu_bytes = std::fs::read(dirs[1].path().join("timeseries.csv")).unwrap();
    assert!(native.len() > 100_000, "{} bytes", native.len());
    assert!(
        native == fmu_bytes,
        "timeseries.csv differs between the native and the fmu backends"
    );
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (a, b) = (summary(dirs[0].path()), summary(dirs[1].path()));
    assert_eq!(a["controller"], "native");
    assert_eq!(b["controller"], "fmu");
    assert_eq!(a["metrics"], b["metrics"]);
}

#[test]
fn an_fmu_that_is_not_the_controller_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::from_toml_str(SCENARIO, Path::new("backends.toml")).unwrap();
    let options = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        backend: Some(Backend::Fmu),
        fmu: Some(dir.path().join("missing.fmu")),
        ..RunOptions::default()
    };
    let e = run_scenario(&scenario, &options).unwrap_err();
    assert!(e.to_string().contains("missing.fmu"), "{e}");
}

/// The FMI 3.0 controller FMU, packed afresh into `dir` (the library exports both versions'
/// functions, so it must be the one just built).
fn controller_fmu3(dir: &Path) -> PathBuf {
    let out = dir.join("FormationController3.fmu");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(workspace())
        .args([
            "run",
            "--release",
            "-p",
            "controller_fmu",
            "--bin",
            "pack",
            "--",
        ])
        .args(["--fmi-version", "3", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(
        status.success() && out.exists(),
        "could not pack {}",
        out.display()
    );
    out
}

#[test]
fn the_fmi3_controller_flies_the_same_bytes_as_the_fmi2_one() {
    let fmu2 = controller_fmu();
    let packed = tempfile::tempdir().unwrap();
    let fmu3 = controller_fmu3(packed.path());
    // The FMI 3.0 FMU comes from the scenario file's `fmu` key, the FMI 2.0 one from the
    // run options.
    let with_fmu3 = SCENARIO.replace(
        "[controller]\n",
        &format!("[controller]\nfmu = {:?}\n", fmu3.display().to_string()),
    );
    let runs = [
        (
            Scenario::from_toml_str(SCENARIO, Path::new("fmi2.toml")).unwrap(),
            Some(fmu2),
        ),
        (
            Scenario::from_toml_str(&with_fmu3, Path::new("fmi3.toml")).unwrap(),
            None,
        ),
    ];
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    for (dir, (scenario, fmu)) in dirs.iter().zip(runs) {
        let options = RunOptions {
            out_dir: Some(dir.path().to_path_buf()),
            backend: Some(Backend::Fmu),
            fmu,
            ..RunOptions::default()
        };
        run_scenario(&scenario, &options).unwrap_or_else(|e| panic!("{}: {e}", scenario.name));
    }
    let bytes = |d: &tempfile::TempDir| std::fs::read(d.path().join("timeseries.csv")).unwrap();
    let (two, three) = (bytes(&dirs[0]), bytes(&dirs[1]));
    assert!(two.len() > 100_000, "{} bytes", two.len());
    assert!(
        two == three,
        "timeseries.csv differs between the FMI 2.0 and the FMI 3.0 controller"
    );
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dirs[1].path().join("summary.json")).unwrap(),
    )
    .unwrap();
    let flown = summary["fmu"].as_str().unwrap_or_default();
    assert!(flown.ends_with("FormationController3.fmu"), "{flown}");
}
