//! Chapter 5 of the thesis in our tank: what figures 5.7 to 5.12 show, asserted on the
//! shipped scenarios (`models/scenarios/fig5_*.toml`: the 50 ft tank, motion capture at
//! 20 Hz with noise, tracking loss and differenced course and turn rate). Each claim is
//! checked over three seeds (three noise and dropout draws), as the thesis shows three test
//! runs per figure. Release mode: `cargo test --release -p harness --test thesis_tank`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod thesis_support;

use thesis_support::{fly, get};

const SEEDS: std::ops::RangeInclusive<u64> = 1..=3;

#[test]
fn fig5_7_the_submarine_aligns_with_the_virtual_vehicle() {
    for seed in SEEDS {
        let m = fly("fig5_7_virtual_parallel", Some(seed), &[]).metrics;
        let p = get(m.order_parameter_final, "p");
        let settled = get(m.time_to_order_0_99_s, "settled");
        let range = get(m.order_parameter_range_last_quarter, "range");
        eprintln!("fig5_7 seed {seed}: |p| {p:.5} (course error {:.2} deg), settled {settled} s, late range {range:.5}, walls {:?}", 2.0 * p.acos().to_degrees(), m.wall_contacts);
        // Two vehicles: |p| = cos(d / 2); 0.999 is a course difference under 5 degrees.
        assert!(p > 0.999, "seed {seed}: {m:?}");
        assert!(settled < 8.0, "seed {seed}: aligned only at {settled} s");
        assert_eq!(m.wall_contacts, Some(0), "seed {seed}");
    }
}

#[test]
fn fig5_8_the_submarine_circles_with_a_small_steady_offset() {
    for seed in SEEDS {
        let m = fly("fig5_8_virtual_circular", Some(seed), &[]).metrics;
        let centre = get(m.virtual_center_offset_m, "centre offset");
        let radius = get(m.virtual_radius_offset_m, "radius offset");
        let turn = get(m.turn_rate_mean_last_quarter_rad_s, "turn rate");
        eprintln!("fig5_8 seed {seed}: centre offset {centre:.3} m, radius offset {radius:+.3} m, turn rate {turn:.3} rad/s, walls {:?}", m.wall_contacts);
        // The thesis's tank run settled at an offset of about 0.1 m, which it puts down to
        // the measurement noise; ours, with our guess of that noise, has about half of it:
        // 0.037 to 0.076 m for the centres and 0.024 to 0.062 m inside the virtual circle
        // (seeds 1 to 20). The bounds: the centres 0.02 m apart at least (the noise leaves an
        // offset; noise-free the law closes it) and at most 0.15 m, the thesis's offset and
        // half of it again; the radius within the thesis's 0.1 m. Without the coupling term
        // (K = 0) the boat keeps the centre it started with, 0.44 to 0.55 m off (seeds 1 to 3).
        assert!(
            (0.02..0.15).contains(&centre),
            "seed {seed}: centre offset {centre} m"
        );
        assert!(radius.abs() < 0.1, "seed {seed}: radius offset {radius} m");
        assert!(turn > 0.0, "seed {seed}: turning clockwise");
        assert_eq!(m.wall_contacts, Some(0), "seed {seed}");
    }
}

/// The courses of fig5_9's start, replaced by `+-half` radians.
fn courses(half: f64) -> [(String, String); 2] {
    [
        (
            "y = 0.6, course = 0.4,".to_owned(),
            format!("y = 0.6, course = {half},"),
        ),
        (
            "y = -0.6, course = -0.4,".to_owned(),
            format!("y = -0.6, course = {},", -half),
        ),
    ]
}

fn two_boats_align(name: &str) {
    // The thesis's starts differ by 30 to 55 degrees; the scenario has 46.
    for (seed, degrees) in [(1, 46.0), (2, 30.0), (3, 55.0)] {
        let half = f64::to_radians(degrees) / 2.0;
        let edits = courses(half);
        let edits: Vec<(&str, &str)> = edits
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        let m = fly(name, Some(seed), &edits).metrics;
        let p = get(m.order_parameter_final, "p");
        eprintln!("{name} seed {seed}, {degrees} degrees apart: |p| {p:.5}, settled {:?} s, walls {:?}, collisions {:?}", m.time_to_order_0_99_s, m.wall_contacts, m.collisions);
        assert!(p > 0.99, "{name} seed {seed}: {m:?}");
        assert!(m.time_to_order_0_99_s.is_some(), "{name} seed {seed}");
        assert_eq!(m.wall_contacts, Some(0), "{name} seed {seed}");
        assert_eq!(m.collisions, Some(0), "{name} seed {seed}");
    }
}

#[test]
fn fig5_9_two_submarines_turn_parallel() {
    two_boats_align("fig5_9_two_sub_parallel");
}

#[test]
fn fig5_11_two_submarines_turn_parallel_with_the_observer() {
    two_boats_align("fig5_11_two_sub_parallel_observer");
}

/// The same run with the coupling term of the circular law (2.4) off (K = 0): each boat
/// keeps its own centre, and only the noise moves it.
const UNCOUPLED: [(&str, &str); 1] = [("\nK = 1.0\n", "\nK = 0.0\n")];

fn two_boats_circle(name: &str) {
    let radius0 = 3.0; // 1 / omega0
    for seed in SEEDS {
        let m = fly(name, Some(seed), &[]).metrics;
        let turn = get(m.turn_rate_mean_last_quarter_rad_s, "turn rate");
        let early = get(m.center_spread_first_quarter_m, "early spread");
        let late = get(m.center_spread_last_quarter_m, "late spread");
        let radius = get(m.radius_mean_last_quarter_m, "radius");
        let alone = fly(name, Some(seed), &UNCOUPLED).metrics;
        let alone_early = get(alone.center_spread_first_quarter_m, "early spread");
        let alone_late = get(alone.center_spread_last_quarter_m, "late spread");
        eprintln!("{name} seed {seed}: turn rate {turn:.3} rad/s, spread {early:.3} -> {late:.3} m (uncoupled {alone_early:.3} -> {alone_late:.3} m), radius {radius:.3} m, walls {:?}, collisions {:?}", m.wall_contacts, m.collisions);
        // omega0 = 1/3 > 0: counter-clockwise, a positive turn rate.
        assert!(turn > 0.0, "{name} seed {seed}: turning the wrong way");
        // The thesis: the centroid difference does not grow. Ours shrinks, and by more than
        // the noise can shrink it: the spread of the last quarter is under half that of the
        // first (measured over seeds 1 to 20: 0.18 to 0.29 of it with the true states, 0.25
        // to 0.53 with the observer; 0.3 -> under 0.1 m and 0.4 -> 0.13 m as the notes say),
        // where the same noise leaves an uncoupled pair's spread (K = 0, flown here from the
        // same start) at more than three quarters of its first-quarter value.
        assert!(
            late < early / 2.0,
            "{name} seed {seed}: spread {early} -> {late} m"
        );
        assert!(
            alone_late > 0.75 * alone_early,
            "{name} seed {seed}: uncoupled spread {alone_early} -> {alone_late} m"
        );
        // The claim's 3 m circle within 0.2 m: twice the radius offset the thesis measured in
        // the tank and put down to the measurement noise (figure 5.8, 0.1 m). Ours sits 0.05
        // to 0.16 m inside (seeds 1 to 20; 2.9 m as the notes say).
        assert!(
            (radius - radius0).abs() < 0.2,
            "{name} seed {seed}: radius {radius} m, 1/omega0 = 3 m"
        );
        assert_eq!(m.wall_contacts, Some(0), "{name} seed {seed}");
        assert_eq!(m.collisions, Some(0), "{name} seed {seed}");
    }
}

#[test]
fn fig5_10_two_submarines_circle_the_right_way() {
    two_boats_circle("fig5_10_two_sub_circular");
}

#[test]
fn fig5_12_two_submarines_circle_the_right_way_with_the_observer() {
    two_boats_circle("fig5_12_two_sub_circular_observer");
}
