//! Vehicle files: the shipped ones load, and bad ones are rejected naming file, line and key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::vehicle::{ParamsError, VehicleParams};
use std::path::{Path, PathBuf};

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(name)
}

fn albacore_text() -> String {
    std::fs::read_to_string(model("albacore.toml")).unwrap()
}

#[test]
fn albacore_equals_the_file_and_table_4_1() {
    let from_file = VehicleParams::from_file(&model("albacore.toml")).unwrap();
    assert_eq!(VehicleParams::albacore(), from_file);
    let p = from_file;
    // Table 4.1 verbatim.
    assert_eq!(p.mass, 7.79);
    assert_eq!((p.length, p.width, p.height), (0.991, 0.165, 0.165));
    assert_eq!(p.inertia, [0.212, 0.393, 0.393]);
    assert_eq!(p.reference_areas, [0.0214, 0.128, 0.128]);
    assert_eq!((p.elevator_area, p.rudder_area), (0.0016, 0.0019));
    // Slightly positive: 0.5 % of the weight, 0.38 N (section 5.1, docs/design.md).
    let lift = p.net_lift();
    assert!(
        (lift - 0.005 * p.mass * p.gravity).abs() < 0.005,
        "net lift {lift}"
    );
    // The 35 N of (4.1) and the steady speed at full thrust, 4.05 m/s.
    assert_eq!(p.max_thrust, 35.0);
    assert!((p.steady_speed(1.0) - 4.05).abs() < 0.01);
}

#[test]
fn spheroid_variant_differs_only_in_roll_inertia() {
    let s = VehicleParams::from_file(&model("albacore_spheroid.toml")).unwrap();
    let mut a = VehicleParams::albacore();
    // 2/5 m R^2 of a solid spheroid of radius 0.0825 m.
    let i1 = 0.4 * a.mass * 0.0825_f64.powi(2);
    assert!(
        (s.inertia[0] - i1).abs() < 1e-4,
        "I1 {} vs {i1}",
        s.inertia[0]
    );
    a.inertia[0] = s.inertia[0];
    a.name = s.name.clone();
    assert_eq!(a, s);
}

/// Replaces the first occurrence of `from` (which must exist) and parses.
fn parse_edited(from: &str, to: &str) -> ParamsError {
    let text = albacore_text();
    assert!(
        text.contains(from),
        "fixture: {from:?} not in albacore.toml"
    );
    let edited = text.replacen(from, to, 1);
    VehicleParams::from_toml_str(&edited, "edited.toml").unwrap_err()
}

fn line_of(needle: &str) -> usize {
    albacore_text()
        .lines()
        .position(|l| l.starts_with(needle))
        .unwrap()
        + 1
}

fn assert_names(e: &ParamsError, line: usize, key: &str) {
    let text = e.to_string();
    println!("{text}");
    assert_eq!(e.line(), line, "{text}");
    assert_eq!(e.key(), Some(key), "{text}");
    assert!(text.starts_with(&format!("edited.toml:{line}:")), "{text}");
    assert!(text.contains(key), "{text}");
}

#[test]
fn unknown_key_is_named() {
    let e = parse_edited("mass = 7.79", "mass = 7.79\nmasss = 1.0");
    assert_names(&e, line_of("mass = 7.79") + 1, "table_4_1.masss");
    assert!(e.to_string().contains("unknown field"));
}

#[test]
fn wrong_type_is_named() {
    let e = parse_edited("water_density = 998.0", "water_density = \"fresh\"");
    assert_names(&e, line_of("water_density"), "hydrodynamics.water_density");
}

#[test]
fn negative_mass_is_named() {
    let e = parse_edited("mass = 7.79", "mass = -7.79");
    assert_names(&e, line_of("mass = "), "table_4_1.mass");
    assert!(e.to_string().contains("positive"));
}

#[test]
fn inertia_breaking_the_triangle_inequality_is_named() {
    let e = parse_edited(
        "inertia = [0.212, 0.393, 0.393]",
        "inertia = [0.9, 0.393, 0.393]",
    );
    assert_names(&e, line_of("inertia = "), "table_4_1.inertia");
    assert!(e.to_string().contains("triangle inequality"));
}

#[test]
fn missing_key_and_nested_tables_are_named() {
    let e = parse_edited("time_constant = 0.2\n", "");
    println!("{e}");
    assert_eq!(e.key(), Some("actuators.thrust.time_constant"), "{e}");
    let e = parse_edited("rate_limit = 6.7", "rate_limit = -1.0");
    assert_names(
        &e,
        line_of("rate_limit = 6.7"),
        "actuators.rudder.rate_limit",
    );
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let e = VehicleParams::from_file(Path::new("/nonexistent/boat.toml")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/boat.toml"));
}

#[test]
fn malformed_toml_names_the_line() {
    let e = parse_edited("length = 0.991", "length = = 0.991");
    println!("{e}");
    assert_eq!(e.line(), line_of("length"));
}

#[test]
fn autopilot_section_sets_the_gains_and_is_checked() {
    use plant::autopilot::{YawRateAutopilot, DEFAULT_GAIN, DEFAULT_INTEGRAL_GAIN};
    let p = VehicleParams::albacore();
    assert_eq!(
        (p.autopilot.gain, p.autopilot.integral_gain),
        (DEFAULT_GAIN, DEFAULT_INTEGRAL_GAIN)
    );
    // The thesis's proportional loop (figure 5.4) from the file.
    let text = albacore_text().replacen("integral_gain = 2.0", "integral_gain = 0.0", 1);
    let thesis = VehicleParams::from_toml_str(&text, "p_only.toml").unwrap();
    let ap = YawRateAutopilot::new(&thesis);
    assert_eq!((ap.gain, ap.integral_gain), (0.8, 0.0));
    // Without the section: the defaults.
    let cut = albacore_text();
    let cut = &cut[..cut.find("[autopilot]").unwrap()];
    let without = VehicleParams::from_toml_str(cut, "no_autopilot.toml").unwrap();
    assert_eq!(without.autopilot, p.autopilot);
    // A negative gain is refused, naming the key and its line.
    let e = parse_edited("gain = 0.8 ", "gain = -0.8 ");
    assert_names(&e, line_of("gain = 0.8 "), "autopilot.gain");
}
