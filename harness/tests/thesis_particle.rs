//! Chapters 2 and 3 of the thesis on the particle plant: what figures 2.2, 2.3, 3.3 and 3.4
//! show, asserted on the shipped scenarios over seeds 1 to 4 (random starts).
//! Release mode: `cargo test --release -p harness --test thesis_particle`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod thesis_support;

use thesis_support::{fly, get};

const SEEDS: std::ops::RangeInclusive<u64> = 1..=4;

fn parallel(name: &str) {
    for seed in SEEDS {
        let m = fly(name, Some(seed), &[]).metrics;
        let p = get(m.order_parameter_final, "p");
        eprintln!(
            "{name} seed {seed}: |p| {p:.6}, settled {:?} s",
            m.time_to_order_0_99_s
        );
        assert!(
            p > 0.99 && m.time_to_order_0_99_s.is_some(),
            "{name} seed {seed}: {m:?}"
        );
    }
}

fn circular(name: &str, observer: bool) {
    for seed in SEEDS {
        let m = fly(name, Some(seed), &[]).metrics;
        let spread = get(m.center_spread_final_m, "spread");
        let radius = get(m.radius_mean_last_quarter_m, "radius");
        eprintln!("{name} seed {seed}: spread {spread:.5} m, radius {radius:.4} m, estimate errors {:?} m/s {:?} m", m.estimate_error_final, m.position_estimate_error_final_m);
        assert!(spread < 0.05, "{name} seed {seed}: {m:?}");
        assert!(
            (radius * 0.25 - 1.0).abs() < 0.02,
            "{name} seed {seed}: radius {radius} m"
        );
        if observer {
            // Figure 3.4: the estimate errors approach zero in steady state.
            let velocity = get(m.estimate_error_final, "velocity error");
            let position = get(m.position_estimate_error_final_m, "position error");
            assert!(
                velocity < 0.01 && position < 0.01,
                "{name} seed {seed}: {m:?}"
            );
        }
    }
}

#[test]
fn fig2_2_particles_align() {
    parallel("fig2_2_parallel_particle");
}

#[test]
fn fig3_3_particles_align_with_the_observer() {
    parallel("fig3_3_parallel_observer_particle");
}

#[test]
fn fig2_3_particles_share_one_circle() {
    circular("fig2_3_circular_particle", false);
}

#[test]
fn fig3_4_particles_share_one_circle_with_the_observer_and_its_errors_vanish() {
    circular("fig3_4_circular_observer_particle", true);
}
