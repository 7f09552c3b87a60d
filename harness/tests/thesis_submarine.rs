//! Chapter 4 of the thesis on our submarine plant: what figures 4.2 to 4.6 show, asserted on
//! the shipped scenarios (`models/scenarios/fig4_*.toml`). Release mode:
//! `cargo test --release -p harness --test thesis_submarine`.
//!
//! The thresholds are physical, not fitted: depth within 5 cm, |p_theta| > 0.99,
//! radius within 5 % of 1/omega0 (to the common centre and to each boat's own), circle
//! centres within that 5 % of each other, an oscillation threshold of 0.05 rad/s RMS of the
//! turn rate about its own mean, ten times what the full-state parallel run (figure 4.2)
//! leaves (about 0.005 rad/s, the boats' residual roll-yaw coupling), and steady flight below
//! 0.02 rad/s. Claims that hold from most starts but not all are counted over 40 seeds with
//! a threshold whose binomial odds are in the test.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod thesis_support;

use thesis_support::{
    columns, final_paths, fit_circle, fly, fly_seeds, get, hull_contacts, workspace,
};

/// Figure 4.4's oscillation: RMS turn rate about its mean over the last quarter, rad/s.
const OSCILLATING: f64 = 0.05;
/// Below this the boats fly steadily, rad/s.
const STEADY: f64 = 0.02;

#[test]
fn fig4_2_five_submarines_align_and_hold_depth() {
    for seed in 1..=4 {
        let m = fly("fig4_2_parallel_sub", Some(seed), &[]).metrics;
        let p = get(m.order_parameter_final, "order");
        let settled = get(m.time_to_order_0_99_s, "time to 0.99");
        let depth = get(m.depth_error_max_m, "depth max");
        let osc = get(m.turn_rate_oscillation_last_quarter_rad_s, "oscillation");
        eprintln!("fig4_2 seed {seed}: |p| {p:.5}, settled {settled} s, depth max {depth:.4} m, oscillation {osc:.4} rad/s");
        assert!(p > 0.99 && settled < 40.0, "seed {seed}: {m:?}");
        assert!(depth < 0.05, "seed {seed}: depth off by {depth} m");
        assert!(osc < STEADY, "seed {seed}: still turning, {osc} rad/s");
        assert_eq!(m.collisions, Some(0));
    }
}

/// Figure 4.3's run, flown for 240 s instead of 120: from some starts of its 20 m box the
/// centres take longer than 120 s to gather (the scenario's notes say so).
const LONGER: (&str, &str) = ("duration = 120.0", "duration = 240.0");

#[test]
fn fig4_3_five_submarines_circle_at_one_over_omega0() {
    let omega0: f64 = 0.25;
    let radius0 = 1.0 / omega0;
    let mut collision_free = 0;
    for seed in 1..=4 {
        let run = fly("fig4_3_circular_sub", Some(seed), &[LONGER]);
        let m = &run.metrics;
        let radius = get(m.radius_mean_last_quarter_m, "radius");
        let turn = get(m.turn_rate_mean_last_quarter_rad_s, "turn rate");
        let speed = get(m.speed_mean_last_quarter_m_s, "speed");
        let depth = get(m.depth_error_max_m, "depth max");
        let early = get(m.center_spread_first_quarter_m, "early spread");
        let late = get(m.center_spread_last_quarter_m, "late spread");
        let last = get(m.center_spread_final_m, "final spread");
        eprintln!("fig4_3 seed {seed}: radius {radius:.3} m, turn rate {turn:.4} vs s omega0 {:.4}, spread {early:.3} -> {late:.3} m (final {last:.3}), depth max {depth:.4} m", speed * omega0);
        // One circle, not five: the centres (2.3) draw together. Without the coupling term
        // each boat keeps its own centre and the spread stays what the start gave it (2 to
        // 15 m from these 20 m boxes); the law shrinks it by more than ten times within the
        // run, as fig 4.6's test asks of the observer. And at the end every centre is
        // within 0.2 m of the mean one: a boat whose centre is d from the common centre
        // strays between 4 - d and 4 + d m from it, so d < 0.2 m is the radius's own 5 %.
        // Measured in 240 s over seeds 1 to 40: the spread falls from 1 to 13 m in the first
        // quarter to 0.011 to 0.031 m in the last in 39 of 40; seed 20's group stays split
        // (7.7 m at the end). In the scenario's 120 s, 5 of 40 are still gathering (seeds 5,
        // 6, 20, 28 and 33 at 1.2 to 11 m).
        assert!(
            late < early / 10.0,
            "seed {seed}: spread {early} -> {late} m"
        );
        assert!(last < 0.05 * radius0, "seed {seed}: final spread {last} m");
        // The radius to each boat's own centre, from a circle fitted to its positions over
        // its last turn (2 pi / turn rate, 21 s), which sees no course: 4 m within the same
        // 5 %.
        let lap = std::f64::consts::TAU / turn;
        for (k, path) in final_paths(run.out.path(), lap).iter().enumerate() {
            let (_, own) = fit_circle(path);
            eprintln!("  boat {k}: own circle {own:.3} m");
            assert!(
                (own * omega0 - 1.0).abs() < 0.05,
                "seed {seed} boat {k}: own circle of {own} m"
            );
        }
        // The common circle's radius, and the turn rate s_k omega0 (4.4).
        assert!(
            (radius * omega0 - 1.0).abs() < 0.05,
            "seed {seed}: radius {radius} m, 1/omega0 = 4 m"
        );
        assert!(
            (turn / (speed * omega0) - 1.0).abs() < 0.05,
            "seed {seed}: turn rate {turn} rad/s, s omega0 = {}",
            speed * omega0
        );
        // The thesis's boats are points; ours have hulls, and on one circle two of them may
        // meet (seeds 1, 3 and 4 of these): they rub along each other and the pair drifts off
        // its depth (up to 0.8 m) until they part. Depth is the thesis's claim where no hulls
        // touched.
        let collisions = m.collisions.expect("submarines count contacts");
        if collisions == 0 {
            collision_free += 1;
            assert!(depth < 0.05, "seed {seed}: depth off by {depth} m");
        }
    }
    assert!(collision_free >= 1, "every run had its hulls touching");
}

#[test]
fn the_circle_fit_finds_a_known_circle() {
    // 1.3 turns of a 4 m circle about (2, -7), each point pushed 1 cm in or out.
    let points: Vec<[f64; 2]> = (0..400)
        .map(|i| {
            let a = 0.02 * i as f64;
            let r = 4.0 + if i % 2 == 0 { 0.01 } else { -0.01 };
            [2.0 + r * a.cos(), -7.0 + r * a.sin()]
        })
        .collect();
    let (c, r) = fit_circle(&points);
    assert!(
        (c[0] - 2.0).abs() < 1e-3 && (c[1] + 7.0).abs() < 1e-3,
        "{c:?}"
    );
    assert!((r - 4.0).abs() < 1e-3, "{r}");
}

#[test]
fn fig4_4_fixed_gain_observer_keeps_oscillating_and_fig4_5_schedule_converges() {
    // The claims: with the fixed particle gains the observer-based parallel formation does not
    // settle on the submarines (figure 4.4: it keeps oscillating about the formation), with
    // the scheduled gain it converges (figure 4.5). Neither holds from every start in our
    // model, so each is tested as "in most seeds", over 40 seeds (the same starts for both:
    // the scenarios share box and seed). A run has converged when |p_theta| > 0.99 and its
    // turn-rate RMS about each boat's mean over the last quarter is below STEADY (5 times
    // the full-state fig 4.2's residual); the fixed gain has not settled when that RMS is
    // above STEADY.
    //
    // The threshold: at least 26 of 40. If the claim were false (a rate p <= 1/2), the
    // chance of 26 or more of 40 is at most P(X >= 26 | n = 40, p = 1/2) = 0.040; at the
    // rates measured here (32 and 33 of 40, p = 0.8 and 0.825) the chance of fewer than 26
    // is 0.008 and 0.002, so a change to the plant that reshuffles which seeds fail leaves
    // the test passing unless it changes the rates. Contacts between hulls are counted in,
    // not excused: they are part of our model (about half of the scheduled runs touch, and
    // most of those converge anyway).
    //
    // Measured (seeds 1 to 40): the fixed gain settles in 8 (9 to 11, 23, 25, 29, 31, 40);
    // 22 keep a limit cycle above OSCILLATING (0.05 to 0.18 rad/s) and 10 weave at 0.029 to
    // 0.050 rad/s. The schedule converges in 33; in 3, 6, 13, 18, 28, 30 and 33 the large
    // early gain drives the turn-rate commands between their limits and the group stays split
    // or chatters. Only 22 of 40 fixed-gain runs show the large limit cycle, so "oscillates"
    // is asserted as "does not settle", and the large cycle only on the scenario's own seed.
    let seeds: Vec<u64> = (1..=40).collect();
    let fixed = fly_seeds("fig4_4_observer_oscillation_sub", &seeds);
    let scheduled = fly_seeds("fig4_5_scheduled_parallel_sub", &seeds);
    let (mut unsettled, mut converged) = (0, 0);
    for ((seed, fixed), scheduled) in seeds.iter().zip(&fixed).zip(&scheduled) {
        let osc_fixed = get(fixed.turn_rate_oscillation_last_quarter_rad_s, "osc");
        let osc_sched = get(scheduled.turn_rate_oscillation_last_quarter_rad_s, "osc");
        let p_fixed = get(fixed.order_parameter_final, "p");
        let p_sched = get(scheduled.order_parameter_final, "p");
        eprintln!(
            "seed {seed}: fixed K |p| {p_fixed:.4} osc {osc_fixed:.4} contacts {:?}; scheduled |p| {p_sched:.4} osc {osc_sched:.4} depth {:.4} contacts {:?}",
            fixed.collisions,
            get(scheduled.depth_error_max_m, "depth"),
            scheduled.collisions,
        );
        if osc_fixed > STEADY {
            unsettled += 1;
        }
        if p_sched > 0.99 && osc_sched < STEADY {
            converged += 1;
        }
    }
    let n = seeds.len();
    eprintln!("fixed gain unsettled in {unsettled} of {n} seeds, scheduled converged in {converged} of {n}");
    assert!(
        unsettled >= 26,
        "only {unsettled} of {n} fixed-gain runs stay unsettled"
    );
    assert!(
        converged >= 26,
        "only {converged} of {n} scheduled runs converge"
    );
    // The scenarios' own seed shows both claims, the fixed gain's large cycle too.
    let (fixed, scheduled) = (&fixed[0], &scheduled[0]);
    let osc_fixed = get(fixed.turn_rate_oscillation_last_quarter_rad_s, "osc");
    let osc_sched = get(scheduled.turn_rate_oscillation_last_quarter_rad_s, "osc");
    assert!(osc_fixed > OSCILLATING, "{fixed:?}");
    let p_sched = get(scheduled.order_parameter_final, "p");
    assert!(p_sched > 0.99 && osc_sched < STEADY, "{scheduled:?}");
    assert!(get(scheduled.depth_error_max_m, "depth") < 0.05);
}

#[test]
fn the_oscillation_metric_matches_the_logged_turn_rates() {
    // Independent of metrics.rs: the RMS of each boat's logged turn rate about its own mean
    // over t >= 3/4 of the run, pooled.
    let run = fly(
        "fig4_4_observer_oscillation_sub",
        None,
        &[("duration = 120.0", "duration = 40.0")],
    );
    let rows = columns(run.out.path(), &["turn_rate"]);
    let end = rows.iter().map(|r| r.0).fold(0.0, f64::max);
    let mut by_vehicle: Vec<Vec<f64>> = vec![Vec::new(); 5];
    for (t, k, v) in &rows {
        if *t >= end * 0.75 {
            by_vehicle[*k].push(v[0]);
        }
    }
    let (mut sum, mut n) = (0.0, 0usize);
    for v in &by_vehicle {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        sum += v.iter().map(|x| (x - mean).powi(2)).sum::<f64>();
        n += v.len();
    }
    let expected = (sum / n as f64).sqrt();
    let got = get(run.metrics.turn_rate_oscillation_last_quarter_rad_s, "osc");
    assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
    assert_eq!(
        n,
        5 * 201,
        "40 s at 20 Hz: the last quarter is t = 30 to 40 s"
    );
}

#[test]
fn fig4_6_small_gain_observer_approaches_the_circle() {
    let omega0 = 0.25;
    let flown = fly("fig4_6_circular_observer_sub", None, &[]);
    let m = &flown.metrics;
    let early = get(m.center_spread_first_quarter_m, "early spread");
    let late = get(m.center_spread_last_quarter_m, "late spread");
    let radius = get(m.radius_mean_last_quarter_m, "radius");
    let depth = get(m.depth_error_max_m, "depth");
    eprintln!("fig4_6: spread {early:.3} -> {late:.4} m (final {:.4}), radius {radius:.3} m, depth max {depth:.4} m", get(m.center_spread_final_m, "final"));
    assert!(late < early / 10.0, "spread {early} -> {late} m");
    assert!(late < 0.15, "late spread {late} m");
    assert!((radius * omega0 - 1.0).abs() < 0.05, "radius {radius} m");
    // The thesis's boats are points; ours have hulls, and on one 4 m circle they meet (here
    // vehicles 0 and 1 at 18 s, 2 and 3 at 41 s). A collision knocks a boat off depth by
    // tens of centimetres whatever the depth law (without hull colliders both the former
    // fixed PI and this one hold 8 mm over seeds 1 to 8; with them, up to 0.65 and 0.84 m);
    // how far it still is at the start of the second half depends on when it was hit
    // (0.109 m here for vehicle 3, hit at 41 s). So: the thesis's 5 cm over the second half
    // for a boat that touched no other, and from 30 s after its last contact for one that
    // did (0.017 m at most over seeds 1 to 8).
    let contacts = hull_contacts(
        &flown.out.path().join("timeseries.csv"),
        &workspace().join("models/albacore.toml"),
        0.005,
    );
    let duration = 120.0;
    for k in 0..5 {
        let from = contacts
            .last_touch
            .get(&k)
            .map_or(duration / 2.0, |t| (t + 30.0).max(duration / 2.0));
        let off = columns(flown.out.path(), &["depth"])
            .into_iter()
            .filter(|(t, v, _)| *v == k && *t >= from)
            .map(|(_, _, c)| (c[0] - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!("fig4_6 vehicle {k}: last contact {:?} s, off depth by at most {off:.4} m from {from} s", contacts.last_touch.get(&k));
        assert!(
            off < 0.05,
            "vehicle {k}: off depth by {off} m from {from} s"
        );
    }
    assert!(
        !contacts.touching_pairs.is_empty(),
        "no hulls met in this run"
    );
}
