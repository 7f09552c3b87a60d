//! Scenario checks a new user trips over: explicit starting points and depths, the
//! latency, a physics rate that cannot finish, parameter ranges with the line where the
//! value was set, and paths resolved from the scenario file's directory.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::{default_fmu_path, PlantConfig, Scenario, ScenarioError};
use support::workspace;

const BASE: &str = r#"name = "checks"
plant = "submarine"
duration = 10.0
[vehicles]
count = 2
initial = [
  { x = 0.0, y = 0.0, course = 0.0 },
  { x = 3.0, y = 0.0, course = 0.0 },
]
[controller]
backend = "native"
"#;

fn check(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str(text, Path::new("checks.toml"))
}

/// The error of `text`, which must name `key` on `line`.
fn error(text: &str, key: &str, line: usize) -> String {
    let e = check(text).expect_err("accepted");
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    assert_eq!(e.line, Some(line), "{e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("checks.toml:{line}:")),
        "{shown}"
    );
    assert!(
        !shown.contains("00000000000000000000"),
        "numbers print short: {shown}"
    );
    shown
}

#[test]
fn the_base_scenario_is_accepted_without_warnings() {
    let s = check(BASE).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn two_vehicles_starting_at_one_point_are_refused() {
    let text = BASE.replace("x = 3.0, y = 0.0", "x = 0.0, y = 0.0");
    let e = error(&text, "vehicles.initial[1]", 8);
    assert!(e.contains("where vehicle 0 starts"), "{e}");
}

#[test]
fn a_depth_above_the_surface_is_refused() {
    let text = BASE.replace(
        "x = 3.0, y = 0.0, course = 0.0",
        "x = 3.0, y = 0.0, course = 0.0, depth = -50.0",
    );
    let e = error(&text, "vehicles.initial[1].depth", 8);
    assert!(e.contains("-50 m is above the surface"), "{e}");
    let text = BASE.replace(
        "initial = [\n  { x = 0.0, y = 0.0, course = 0.0 },\n  { x = 3.0, y = 0.0, course = 0.0 },\n]",
        "[vehicles.random]\nx = [-4.0, 4.0]\ny = [-4.0, 4.0]\ndepth = [-1.0, 1.0]",
    );
    error(&text, "vehicles.random.depth", 9);
    let text = BASE.replace(
        "x = 3.0, y = 0.0, course = 0.0",
        "x = 3.0, y = 0.0, course = 0.0, speed = -1.0",
    );
    error(&text, "vehicles.initial[1].speed", 8);
}

#[test]
fn a_negative_depth_setpoint_names_the_override_that_set_it() {
    let text = format!(
        "{BASE}[controller.parameters]\ndepth_setpoint = 1.0\n[[controller.override]]\nvehicles = [1]\nparameters = {{ depth_setpoint = -2.0 }}\n"
    );
    let e = error(
        &text,
        "controller.override[0].parameters.depth_setpoint",
        16,
    );
    assert!(
        e.contains("vehicle 1") && e.contains("above the surface"),
        "{e}"
    );
    // The particle plant has no depth: legal there.
    let particle =
        text.replace("plant = \"submarine\"", "plant = \"particle\"") + "[particle]\norder = 1\n";
    check(&particle).unwrap();
}

#[test]
fn parameter_range_errors_name_the_line_and_print_short_numbers() {
    let text = format!("{BASE}[controller.parameters]\nthrust = 1e300\n");
    let e = error(&text, "controller.parameters.thrust", 13);
    assert!(e.contains("got 1e300"), "{e}");
    let text = format!("{BASE}[controller.parameters]\nK1 = 2.0\n[[controller.override]]\nvehicles = [0]\nparameters = {{ K1 = -0.5 }}\n");
    let e = error(&text, "controller.override[0].parameters.K1", 16);
    assert!(e.contains("vehicle 0") && e.contains("got -0.5"), "{e}");
    let text = format!("{BASE}[controller.parameters]\nformation = 7\n");
    error(&text, "controller.parameters.formation", 13);
}

#[test]
fn a_latency_as_long_as_the_run_is_refused_and_a_long_one_warned() {
    let text = BASE.replace(
        "backend = \"native\"",
        "backend = \"native\"\nlatency = 200",
    );
    let e = error(&text, "controller.latency", 12);
    assert!(
        e.contains("10 s") && e.contains("no command would ever act"),
        "{e}"
    );
    let text = BASE.replace(
        "backend = \"native\"",
        "backend = \"native\"\nlatency = 120",
    );
    let s = check(&text).unwrap();
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert_eq!(s.warnings[0].key.as_deref(), Some("controller.latency"));
    assert_eq!(s.warnings[0].line, Some(12));
}

#[test]
fn a_physics_rate_that_cannot_finish_is_refused() {
    let text = format!(
        "{}[rates]\nphysics_hz = 4000000000\nautopilot_hz = 50\ncontrol_hz = 20\nmocap_hz = 20\nlog_hz = 20\n",
        BASE.replace("duration = 10.0", "duration = 120.0")
    );
    let e = error(&text, "rates.physics_hz", 13);
    assert!(e.contains("480000000000") || e.contains("4.8e11"), "{e}");
}

#[test]
fn legal_but_surprising_rates_and_radio_are_warned() {
    let text = format!(
        "{BASE}[controller.parameters]\ndepth_setpoint = 2.0\n[rates]\nphysics_hz = 200\nautopilot_hz = 50\ncontrol_hz = 20\nmocap_hz = 10\nlog_hz = 20\n[radio]\nmax_depth = 1.0\n"
    );
    let s = check(&text).unwrap();
    let keys: Vec<(Option<&str>, Option<usize>)> = s
        .warnings
        .iter()
        .map(|w| (w.key.as_deref(), w.line))
        .collect();
    assert_eq!(
        keys,
        [
            (Some("rates.mocap_hz"), Some(18)),
            (Some("radio.max_depth"), Some(21))
        ],
        "{:?}",
        s.warnings
    );
}

#[test]
fn paths_in_a_scenario_are_relative_to_its_directory() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("deep/er");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::copy(
        workspace().join("models/albacore.toml"),
        dir.path().join("deep/boat.toml"),
    )
    .unwrap();
    let file = sub.join("s.toml");
    let text = BASE
        .replace(
            "[vehicles]",
            "[submarine]\nvehicle = \"../boat.toml\"\n[vehicles]",
        )
        .replace("backend = \"native\"", "backend = \"fmu\"\nfmu = \"c.fmu\"");
    std::fs::write(&file, text).unwrap();
    let s = Scenario::from_file(&file).unwrap();
    let PlantConfig::Submarine { vehicle, .. } = &s.plant else {
        panic!("submarine")
    };
    assert_eq!(vehicle, &sub.join("../boat.toml"));
    assert!(vehicle.is_file());
    assert_eq!(s.controller.fmu, sub.join("c.fmu"));
}

#[test]
fn every_shipped_scenario_finds_its_vehicle_from_another_directory() {
    // The test's working directory is the harness crate, a subdirectory of the project.
    let mut seen = 0;
    for dir in ["models/scenarios", "models/sweeps/scenarios"] {
        for entry in std::fs::read_dir(workspace().join(dir)).unwrap() {
            let path = entry.unwrap().path();
            let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            if let PlantConfig::Submarine { vehicle, .. } = &s.plant {
                assert!(
                    vehicle.is_file(),
                    "{}: {}",
                    path.display(),
                    vehicle.display()
                );
                seen += 1;
            }
            assert_eq!(s.controller.fmu, default_fmu_path(), "{}", path.display());
        }
    }
    assert!(seen >= 10, "{seen}");
    // The default FMU is the one `pack` writes, under the project root.
    let root = workspace().canonicalize().unwrap();
    let fmu = default_fmu_path();
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), |d| root.join(d));
    assert_eq!(fmu, target.join("fmu/FormationController.fmu"));
}

#[test]
fn a_missing_key_names_the_table_that_lacks_it_not_its_first_key() {
    // At the top level: no key to blame; the line is the document's first.
    let e = check(&BASE.replace("plant = \"submarine\"\n", "")).expect_err("accepted");
    assert_eq!(e.key, None, "{e}");
    assert!(e.message.contains("missing field `plant`"), "{e}");
    assert!(!e.to_string().contains("key `name`"), "{e}");
    // In a [header] table: that table, at its header's line.
    let e = check(&BASE.replace("count = 2\n", "")).expect_err("accepted");
    assert!(e.message.contains("missing field `count`"), "{e}");
    assert_eq!(e.key.as_deref(), Some("vehicles"), "{e}");
    assert_eq!(e.line, Some(4), "{e}");
    // In an inline table: that table.
    let e = check(&BASE.replace("{ x = 3.0, y = 0.0,", "{ x = 3.0,")).expect_err("accepted");
    assert!(e.message.contains("missing field `y`"), "{e}");
    assert_eq!(e.key.as_deref(), Some("vehicles.initial[1]"), "{e}");
    assert_eq!(e.line, Some(8), "{e}");
}
