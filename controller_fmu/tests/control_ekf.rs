//! The Kalman kind (`ObserverKind::Ekf`, ours): exact recovery of a straight-line
//! neighbour's relative velocity without noise, for a straight and for a turning observer
//! (no distance-dependent lag); with seeded Gaussian position noise, a lower velocity error
//! than the thesis observer (3.9) at K1 = 10, K2 = 100 and a normalised estimation error
//! squared consistent with the filter's covariance; the closed loop on second-order
//! particles.
mod control_support;
use control_support::*;
use controller_fmu::control::{ObserverIntegrator, ObserverKind, Params};

fn ekf_params() -> Params {
    observer_params(ObserverKind::Ekf, ObserverIntegrator::Exact, 100.0)
}

/// (1) Noise-free positions, a neighbour on a straight line: the filter's estimate converges
/// to the true relative position and path-frame velocity (3.5) to rounding, as the exact
/// observer's does, while the observer goes straight and while it turns; both integrator
/// settings give the same (the filter is always discretised exactly).
#[test]
fn straight_line_neighbour_is_recovered_exactly() {
    let straight = Track {
        x0: 0.0,
        y0: 0.0,
        course0: 0.4,
        speed: 1.0,
        turn_rate: 0.0,
    };
    let turning = Track {
        turn_rate: -0.3,
        ..straight
    };
    let neighbours = [
        Track {
            x0: 3.0,
            y0: -2.0,
            course0: 2.0,
            speed: 1.3,
            turn_rate: 0.0,
        },
        Track {
            x0: -12.0,
            y0: 9.0,
            course0: -0.7,
            speed: 0.8,
            turn_rate: 0.0,
        },
    ];
    for observer in [straight, turning] {
        for integrator in [ObserverIntegrator::Exact, ObserverIntegrator::Euler] {
            let params = Params {
                observer_integrator: integrator,
                ..ekf_params()
            };
            let worst = run_observer(params, observer, &neighbours, 0.05, 20.0, 10.0);
            eprintln!(
                "turn rate {} {integrator:?}: worst errors after 10 s {worst:?}",
                observer.turn_rate
            );
            for (j, [vel, pos, course]) in worst.iter().copied().enumerate() {
                assert!(
                    vel < 1e-9 && pos < 1e-9 && course < 1e-9,
                    "neighbour {j}: {vel} m/s {pos} m {course} rad"
                );
            }
        }
    }
}
