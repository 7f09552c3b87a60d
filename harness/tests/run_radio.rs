//! The command radio of section 5.1 in the closed loop (`[radio]`): below `max_depth` the
//! link is lost, the motor's failsafe stops the propeller, the autopilot holds the last
//! turn-rate command, and the slightly buoyant boat rises until the link comes back; without
//! `[radio]` nothing changes; bad values are refused with file, line and key.
//! Release mode: `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::Scenario;

use support::{number, number_or_nan, rows, run_native, workspace};

/// Two boats in the parallel formation of section 4.3.2, starting at 0.2 m and told to
/// hold 1 m; RADIO is replaced by the `[radio]` table (or nothing).
const TWO_SUBS: &str = r#"
name = "radio"
plant = "submarine"
duration = DURATION
seed = 7
[submarine]
vehicle = "VEHICLE"
[vehicles]
count = 2
initial = [
  { x = 0.0, y = 0.0, course = 0.0, depth = 0.2, speed = 1.0 },
  { x = 0.0, y = 3.0, course = 1.5, depth = 0.2, speed = 1.0 },
]
[controller]
backend = "native"
[controller.parameters]
formation = 1
K = -1.0
depth_setpoint = 1.0
turn_rate_limit = 0.5
[rates]
control_hz = 20
log_hz = 20
[mocap]
position_noise_std = 0.005
attitude_noise_std = 0.005
dropout_probability = 0.02
dropout_mean_duration = 0.2
RADIO
"#;

fn scenario(radio: &str, duration: f64) -> Scenario {
    let vehicle = workspace().join("models/albacore.toml");
    let text = TWO_SUBS
        .replace("VEHICLE", &vehicle.display().to_string())
        .replace("DURATION", &format!("{duration:.1}"))
        .replace("RADIO", radio);
    Scenario::from_toml_str(&text, Path::new("radio.toml")).unwrap_or_else(|e| panic!("{e}"))
}

const COLUMNS: [&str; 4] = ["depth", "turn_rate_cmd", "thrust_cmd", "act_thrust"];

#[test]
fn below_max_depth_the_boat_loses_the_link_coasts_up_and_gets_it_back() {
    let max_depth = 0.6;
    let duration = 30.0;
    let dir = tempfile::tempdir().unwrap();
    let s = run_native(
        &scenario(&format!("[radio]\nmax_depth = {max_depth}"), duration),
        dir.path(),
    );
    let all = rows(&dir.path().join("timeseries.csv"), &COLUMNS, number);
    let losses = s["metrics"]["radio_loss_periods"].as_array().unwrap();
    assert_eq!(losses.len(), 2, "{s}");
    let mut long_losses = 0;
    for (k, reported) in losses.iter().enumerate() {
        // One row per control period (log rate = control rate), logged after the period's
        // command in the same tick: the link is down exactly in the rows deeper than
        // max_depth. The last row (t = duration) commands nothing.
        let own: Vec<&Vec<f64>> = all
            .iter()
            .filter(|(t, v, _)| *v == k && *t < duration)
            .map(|(_, _, c)| c)
            .collect();
        let down: Vec<bool> = own.iter().map(|r| r[0] > max_depth).collect();
        let expected = down.iter().filter(|&&d| d).count() as u64;
        assert!(expected > 20, "vehicle {k}: only {expected} deep periods");
        assert_eq!(reported.as_u64(), Some(expected), "vehicle {k}");

        let mut intervals = 0;
        let mut i = 0;
        while i < own.len() {
            if !down[i] {
                i += 1;
                continue;
            }
            assert!(i > 0, "vehicle {k} starts above max_depth");
            let last_received = own[i - 1][1];
            let start = i;
            while i < own.len() && down[i] {
                // The autopilot holds the last received turn-rate command, the failsafe
                // commands no thrust and the propeller spins down.
                assert_eq!(own[i][1], last_received, "vehicle {k} row {i}");
                assert_eq!(own[i][2], 0.0, "vehicle {k} row {i}");
                if i > start {
                    assert!(
                        own[i][3] <= own[i - 1][3] + 1e-12,
                        "vehicle {k} row {i}: {} after {}",
                        own[i][3],
                        own[i - 1][3]
                    );
                }
                i += 1;
            }
            if i == own.len() {
                break;
            }
            // The link came back: the boat rose from its deepest point to max_depth.
            intervals += 1;
            let deepest = own[start..i].iter().map(|r| r[0]).fold(0.0, f64::max);
            assert!(deepest > own[i][0], "vehicle {k}: did not rise");
            assert!(own[i][0] <= max_depth);
            // Momentum carries the unpowered boat deeper first; then positive buoyancy lifts
            // it: over the last second of the loss it rises every period.
            if i - start >= 40 {
                for j in i - 20..i {
                    assert!(own[j][0] < own[j - 1][0], "vehicle {k} row {j}: not rising");
                }
            }
            // The propeller stopped at some point of a loss longer than a few periods.
            if i - start >= 40 {
                long_losses += 1;
            }
            if i - start >= 10 {
                assert!(
                    own[i - 1][3].abs() < 1e-3,
                    "vehicle {k}: thrust {}",
                    own[i - 1][3]
                );
            }
            // Thrust comes back with the link.
            assert!(own[i][2] > 0.0, "vehicle {k} row {i}");
        }
        assert!(intervals >= 1, "vehicle {k}: the link never came back");
    }
    assert!(long_losses >= 2, "{long_losses} losses of 2 s or more");
}

#[test]
fn without_radio_the_outputs_are_those_of_a_link_that_never_breaks() {
    let duration = 10.0;
    let absent = tempfile::tempdir().unwrap();
    let never = tempfile::tempdir().unwrap();
    let a = run_native(&scenario("", duration), absent.path());
    let b = run_native(
        &scenario(
            "[radio]\nmax_depth = 1.0e9\ndropout_probability = 0.0",
            duration,
        ),
        never.path(),
    );
    let csv_a = std::fs::read(absent.path().join("timeseries.csv")).unwrap();
    let csv_b = std::fs::read(never.path().join("timeseries.csv")).unwrap();
    assert!(csv_a == csv_b, "timeseries.csv differs");
    let (mut ma, mut mb) = (a["metrics"].clone(), b["metrics"].clone());
    assert_eq!(ma["radio_loss_periods"], serde_json::Value::Null);
    assert_eq!(mb["radio_loss_periods"], serde_json::json!([0, 0]));
    ma.as_object_mut().unwrap().remove("radio_loss_periods");
    mb.as_object_mut().unwrap().remove("radio_loss_periods");
    assert_eq!(ma, mb);
}

#[test]
fn random_dropouts_are_about_the_probability_and_leave_the_motion_capture_alone() {
    let duration = 20.0;
    let p = 0.25;
    let dir = tempfile::tempdir().unwrap();
    let s = run_native(
        &scenario(&format!("[radio]\ndropout_probability = {p}"), duration),
        dir.path(),
    );
    // 400 periods per boat: binomial mean 100, sd 8.7; five sd either side.
    let periods = duration * 20.0;
    let (mean, sd) = (periods * p, (periods * p * (1.0 - p)).sqrt());
    for loss in s["metrics"]["radio_loss_periods"].as_array().unwrap() {
        let n = loss.as_f64().unwrap();
        assert!(
            (n - mean).abs() < 5.0 * sd,
            "{n} losses, expected {mean} +- {sd}"
        );
    }
    // The motion capture draws from its own streams: its measurement at t = 0 (before any
    // command acted) equals the one of a run without radio.
    let plain = tempfile::tempdir().unwrap();
    run_native(&scenario("", duration), plain.path());
    let first = |d: &Path| {
        rows(
            &d.join("timeseries.csv"),
            &["meas_x", "meas_y"],
            number_or_nan,
        )
        .into_iter()
        .take(2)
        .flat_map(|(_, _, c)| c.into_iter().map(f64::to_bits))
        .collect::<Vec<_>>()
    };
    assert_eq!(first(dir.path()), first(plain.path()));
}

fn refused(radio: &str, key: &str) {
    let text = TWO_SUBS
        .replace("VEHICLE", "albacore.toml")
        .replace("DURATION", "1.0")
        .replace("RADIO", radio);
    let e = Scenario::from_toml_str(&text, Path::new("scn/radio.toml"))
        .expect_err("the scenario must be refused");
    let line = text[..text.find(radio).unwrap()].matches('\n').count() + 2;
    assert_eq!(e.file, Path::new("scn/radio.toml"), "{e}");
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    assert_eq!(e.line, Some(line), "{e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("scn/radio.toml:{line}")),
        "{shown}"
    );
    assert!(shown.contains(key), "{shown}");
}

#[test]
fn bad_radio_values_name_file_line_and_key() {
    refused("[radio]\nmax_depth = -1.0", "radio.max_depth");
    refused(
        "[radio]\ndropout_probability = 1.5",
        "radio.dropout_probability",
    );
    refused(
        "[radio]\ndropout_probability = -0.1",
        "radio.dropout_probability",
    );
}

/// Section 5.1's failsafe relies on the boat floating up: with a link that reaches only the
/// top 9.5 cm of the water (6 mm below the 0.089 m at which the boat floats, its centre of
/// mass below the surface), every loss ends with the boat afloat at the surface, only then
/// does the link come back, and the boat dives out of reach again: lose the link, float up,
/// get it back, dive, over and over. Afloat, the waterplane's pitch stiffness holds the nose
/// up against the P term's dive planes; the depth PI's integral winds up while the boat is
/// stuck there (it is held off the setpoint, not closing in on it) until the planes pull it
/// under.
#[test]
fn a_boat_that_lost_the_link_floats_up_to_the_surface_and_gets_it_back_there() {
    let (max_depth, duration) = (0.095, 60.0);
    // The floating depth: the capsule hull (radius 0.0825 m, centre 1 cm above the centre of
    // mass) displacing 1 / 1.005 of its volume; plant/tests/surface.rs solves it by hand.
    let afloat = 0.0889;
    let dir = tempfile::tempdir().unwrap();
    run_native(
        &scenario(&format!("[radio]\nmax_depth = {max_depth}"), duration),
        dir.path(),
    );
    let all = rows(&dir.path().join("timeseries.csv"), &COLUMNS, number);
    for k in 0..2 {
        let own: Vec<&Vec<f64>> = all
            .iter()
            .filter(|(t, v, _)| *v == k && *t < duration)
            .map(|(_, _, c)| c)
            .collect();
        // Never out of the water: the centre stays below the surface, the boat does not fly.
        let shallowest = own.iter().map(|r| r[0]).fold(f64::MAX, f64::min);
        assert!(shallowest > afloat - 0.02, "vehicle {k}: {shallowest}");
        // Every return of the link (thrust commanded again after a period without) is at the
        // surface, and every loss after a return is a dive below max_depth.
        let (mut returns, mut losses) = (0, 0);
        for i in 1..own.len() {
            let (before, now) = (own[i - 1], own[i]);
            if before[2] == 0.0 && now[2] > 0.0 {
                returns += 1;
                assert!(now[0] <= max_depth, "vehicle {k} row {i}: {}", now[0]);
                assert!(
                    (now[0] - afloat).abs() < 0.0065,
                    "vehicle {k} row {i}: {}",
                    now[0]
                );
            }
            if before[2] > 0.0 && now[2] == 0.0 {
                losses += 1;
                assert!(now[0] > max_depth, "vehicle {k} row {i}: {}", now[0]);
            }
        }
        println!("vehicle {k}: shallowest {shallowest:.4} m, link back {returns} times, lost again {losses} times");
        // The first return comes at about 3 s; the integral then takes about 35 s to pull the
        // boat under; after that the cycle repeats every 6 to 7 s (3 to 4 more in 60 s).
        assert!(
            returns >= 3,
            "vehicle {k}: the link came back {returns} times"
        );
        assert!(
            losses >= returns - 1,
            "vehicle {k}: {returns} returns, {losses} dives after them"
        );
    }
}

/// A boat that got the link back at the surface dives back to its setpoint: started afloat
/// (as the failsafe leaves it) with the link up, it breaks free of the surface once the
/// integral has wound the dive planes up, and then holds 1 m.
#[test]
fn a_boat_afloat_with_the_link_dives_back_to_its_setpoint() {
    let duration = 120.0;
    let text = TWO_SUBS
        .replace(
            "VEHICLE",
            &workspace()
                .join("models/albacore.toml")
                .display()
                .to_string(),
        )
        .replace("DURATION", &format!("{duration:.1}"))
        .replace("depth = 0.2,", "depth = 0.0889,")
        .replace("RADIO", "");
    let s =
        Scenario::from_toml_str(&text, Path::new("afloat.toml")).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    run_native(&s, dir.path());
    let all = rows(&dir.path().join("timeseries.csv"), &["depth"], number);
    for k in 0..2 {
        let track: Vec<(f64, f64)> = all
            .iter()
            .filter(|(_, v, _)| *v == k)
            .map(|(t, _, c)| (*t, c[0]))
            .collect();
        let left = track.iter().find(|(_, d)| *d > 0.2).map(|(t, _)| *t);
        let deepest = track.iter().map(|(_, d)| *d).fold(0.0, f64::max);
        let late = track
            .iter()
            .filter(|(t, _)| *t >= duration - 20.0)
            .map(|(_, d)| (d - 1.0).abs())
            .fold(0.0, f64::max);
        println!("vehicle {k}: below 0.2 m at {left:?} s, deepest {deepest:.3} m, off 1 m by at most {late:.4} m over the last 20 s");
        let left = left.unwrap_or_else(|| panic!("vehicle {k} stayed at the surface"));
        assert!(left < 60.0, "vehicle {k}: left the surface at {left} s");
        assert!(late < 0.05, "vehicle {k}: {late} m off over the last 20 s");
    }
}
