//! Scenario files: the shipped ones load; every mistake names file, line and key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::{
    Backend, Coupling, ParamValue, ParticleOrder, PlantConfig, Scenario, ScenarioError, VirtualSpec,
};

use support::workspace;

const PARTICLE: &str = r#"
name = "p"
plant = "particle"
duration = 10.0
seed = 3

[particle]
order = 2
speed = 1.0

[vehicles]
count = 2
initial = [
    { x = 0.0, y = 0.0, course = 0.5 },
    { x = 1.0, y = -2.0, course = -1.0, turn_rate = 0.1 },
]

[controller]
backend = "native"
[controller.parameters]
K = -1.0
formation = 1
use_observer = false

[[controller.override]]
vehicles = [1]
parameters = { K = -2 }

[rates]
physics_hz = 100
control_hz = 20
autopilot_hz = 50
mocap_hz = 20
log_hz = 10
"#;

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str(text, Path::new("scn/test.toml"))
}

/// The line (1-based) on which `needle` first occurs in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in text"));
    text[..at].matches('\n').count() + 1
}

fn expect_error(text: &str, key: &str, line_needle: &str, message_part: &str) {
    let e = load(text).expect_err("the scenario must be refused");
    assert_eq!(e.file, Path::new("scn/test.toml"), "{e}");
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    assert_eq!(e.line, Some(line_of(text, line_needle)), "{e}");
    assert!(e.message.contains(message_part), "{e}");
    let shown = e.to_string();
    assert!(shown.starts_with("scn/test.toml:"), "{shown}");
    assert!(shown.contains(key), "{shown}");
}

#[test]
fn a_particle_scenario_resolves() {
    let s = load(PARTICLE).unwrap();
    assert_eq!(
        s.plant,
        PlantConfig::Particle {
            order: ParticleOrder::Second,
            speed: 1.0
        }
    );
    assert_eq!(s.vehicles(), 2);
    assert_eq!(s.controller.backend, Backend::Native);
    assert_eq!(s.total_ticks(), 1000);
    assert_eq!(s.rates.ticks(s.rates.control_hz), 5);
    assert_eq!(s.initial[1].turn_rate, 0.1);
    // Scenario-wide first (sorted by name), then the override; the integer -2 is a Real.
    assert_eq!(
        s.controller.parameters[1],
        vec![
            ("K".to_owned(), ParamValue::Real(-1.0)),
            ("formation".to_owned(), ParamValue::Integer(1)),
            ("use_observer".to_owned(), ParamValue::Boolean(false)),
            ("K".to_owned(), ParamValue::Real(-2.0)),
        ]
    );
    assert_eq!(s.controller.parameters[0].len(), 3);
}

#[test]
fn unknown_key_names_file_line_key() {
    let text = PARTICLE.replace("seed = 3", "seed = 3\nsede = 4");
    expect_error(&text, "sede", "sede", "unknown field `sede`");
    let text = PARTICLE.replace("order = 2", "order = 2\nspeeed = 1.0");
    expect_error(&text, "particle.speeed", "speeed", "unknown field");
    let text = PARTICLE.replace("log_hz = 10", "log_hz = 10\ncontrol = 20");
    expect_error(&text, "rates.control", "control = 20", "unknown field");
}

#[test]
fn unknown_parameter_names_its_key() {
    let text = PARTICLE.replace("K = -1.0", "Kq = -1.0");
    expect_error(
        &text,
        "controller.parameters.Kq",
        "Kq",
        "unknown controller parameter `Kq`",
    );
}

#[test]
fn wrong_type_names_file_line_key() {
    let text = PARTICLE.replace("duration = 10.0", "duration = \"ten\"");
    expect_error(&text, "duration", "duration", "invalid type");
    let text = PARTICLE.replace("use_observer = false", "use_observer = 0");
    expect_error(
        &text,
        "controller.parameters.use_observer",
        "use_observer",
        "expected a boolean",
    );
    let text = PARTICLE.replace("formation = 1", "formation = 1.5");
    expect_error(
        &text,
        "controller.parameters.formation",
        "formation",
        "expected an integer",
    );
    let text = PARTICLE.replace("course = -1.0,", "course = \"west\",");
    expect_error(
        &text,
        "vehicles.initial[1].course",
        "\"west\"",
        "invalid type",
    );
}

#[test]
fn rate_not_dividing_the_base_clock_names_the_key() {
    let text = PARTICLE.replace("control_hz = 20", "control_hz = 30");
    expect_error(&text, "rates.control_hz", "control_hz", "does not divide");
    let text = PARTICLE.replace("log_hz = 10", "log_hz = 0");
    expect_error(&text, "rates.log_hz", "log_hz", "positive");
}

#[test]
fn negative_count_names_the_key() {
    let text = PARTICLE.replace("count = 2", "count = -2");
    expect_error(&text, "vehicles.count", "count", "-2");
    let text = PARTICLE.replace("count = 2", "count = 3");
    expect_error(
        &text,
        "vehicles.initial",
        "initial =",
        "2 initial conditions",
    );
}

#[test]
fn other_mistakes_name_their_keys() {
    let text = PARTICLE.replace("duration = 10.0", "duration = 10.003");
    expect_error(
        &text,
        "duration",
        "duration",
        "whole number of physics steps",
    );
    let text = PARTICLE.replace("order = 2", "order = 3");
    expect_error(&text, "particle.order", "order", "must be 1");
    let text = PARTICLE.replace("vehicles = [1]", "vehicles = [2]");
    expect_error(
        &text,
        "controller.override[0].vehicles",
        "vehicles = [2]",
        "vehicle 2 does not exist",
    );
    let text = PARTICLE.replace("course = 0.5 }", "course = 0.5, depth = 1.0 }");
    expect_error(
        &text,
        "vehicles.initial[0].depth",
        "x = 0.0",
        "submarine plant only",
    );
    let text = format!("{PARTICLE}\n[mocap]\nposition_noise_std = 0.01\n");
    expect_error(&text, "mocap", "[mocap]", "particle plant");
    let text = PARTICLE.replace("name = \"p\"", "name = \"../p\"");
    expect_error(&text, "name", "name", "directory name");
    let text = format!("{PARTICLE}\n[coupling]\nmode = \"gauss-seidel\"\n");
    expect_error(
        &text,
        "coupling.mode",
        "mode =",
        "unknown variant `gauss-seidel`",
    );
}

#[test]
fn coupling_defaults_to_sequential() {
    assert_eq!(load(PARTICLE).unwrap().coupling, Coupling::Sequential);
    let text = format!("{PARTICLE}\n[coupling]\nmode = \"jacobi\"\n");
    assert_eq!(load(&text).unwrap().coupling, Coupling::Jacobi);
}

#[test]
fn syntax_error_names_the_line() {
    let text = PARTICLE.replace("seed = 3", "seed = = 3");
    let e = load(&text).unwrap_err();
    assert_eq!(e.line, Some(line_of(&text, "seed")), "{e}");
    assert!(e.message.contains("syntax"), "{e}");
}

#[test]
fn virtual_vehicles_are_checked_and_follow_their_paths() {
    let text = format!(
        "{PARTICLE}\n[[virtual]]\nkind = \"circle\"\ncenter = [1.0, 2.0]\nradius = 2.5\nspeed = 0.5\nphase = 0.3\n\n[[virtual]]\nkind = \"straight\"\nx = 1.0\ny = 2.0\ncourse = 0.0\nspeed = 1.0\n"
    );
    let s = load(&text).unwrap();
    assert_eq!(s.virtual_vehicles.len(), 2);
    // Circle: on the circle, velocity tangent (counter-clockwise), turn rate speed / radius.
    let c = s.virtual_vehicles[0];
    for t in [0.0, 1.0, 7.3] {
        let a = c.state_at(t);
        let b = c.state_at(t + 1e-6);
        assert!(((a.x - 1.0).hypot(a.y - 2.0) - 2.5).abs() < 1e-12);
        let course = (b.y - a.y).atan2(b.x - a.x);
        let wrapped = (a.course - course + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(wrapped.abs() < 1e-5, "{wrapped}");
        assert!((a.turn_rate - 0.2).abs() < 1e-15);
        assert!(((b.x - a.x).hypot(b.y - a.y) / 1e-6 - 0.5).abs() < 1e-6);
    }
    assert_eq!(
        s.virtual_vehicles[1],
        VirtualSpec::Straight {
            x: 1.0,
            y: 2.0,
            course: 0.0,
            speed: 1.0
        }
    );
    let bad = text.replace("radius = 2.5", "radius = -2.5");
    expect_error(&bad, "virtual[0].radius", "radius", "positive radius");
    let bad = text.replace("course = 0.0\nspeed = 1.0\n", "speed = 1.0\n");
    expect_error(
        &bad,
        "virtual[1]",
        "[[virtual]]\nkind = \"straight\"",
        "needs `course`",
    );
}

#[test]
fn random_initial_conditions_are_seeded_and_in_the_box() {
    let random = PARTICLE.replace(
        "initial = [\n    { x = 0.0, y = 0.0, course = 0.5 },\n    { x = 1.0, y = -2.0, course = -1.0, turn_rate = 0.1 },\n]",
        "[vehicles.random]\nx = [-5.0, 5.0]\ny = [2.0, 3.0]\nmin_separation = 0.5",
    );
    let random = random.replace("count = 2", "count = 6");
    let a = load(&random).unwrap();
    let b = load(&random).unwrap();
    assert_eq!(a.initial, b.initial);
    let c = load(&random.replace("seed = 3", "seed = 4")).unwrap();
    assert_ne!(a.initial, c.initial);
    for (i, v) in a.initial.iter().enumerate() {
        assert!((-5.0..5.0).contains(&v.x) && (2.0..3.0).contains(&v.y));
        assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&v.course));
        for w in &a.initial[..i] {
            assert!((v.x - w.x).hypot(v.y - w.y) >= 0.5);
        }
    }
    let crowded = random.replace("min_separation = 0.5", "min_separation = 50.0");
    expect_error(
        &crowded,
        "vehicles.random.min_separation",
        "min_separation",
        "cannot place",
    );
}

#[test]
fn shipped_scenarios_load() {
    let dir = workspace().join("models/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(path.file_stem().unwrap().to_str().unwrap(), s.name);
            n += 1;
        }
    }
    assert!(n >= 1);
    let d = Scenario::from_file(&dir.join("default.toml")).unwrap();
    assert_eq!(d.vehicles(), 5);
    assert!(matches!(d.plant, PlantConfig::Submarine { .. }));
    assert_eq!(d.controller.backend, Backend::Fmu);
}
