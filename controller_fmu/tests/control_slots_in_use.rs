//! A controller with more neighbour slots than the group uses steps only the slots in use;
//! its outputs must be those of a controller with exactly as many slots as the group has
//! neighbours, bit for bit, whatever the estimator, law and tracking losses.
//!
//! The oracle is the small controller: it has no unused slot to skip, so every one of its
//! slots is visited as a full pass would. The large controller holds the same neighbours in
//! the same order, spread over its slots with invalid ones between them and after them.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use controller_fmu::control::{
    Controller, Formation, Inputs, NeighbourInputs, NeighbourOutputs, ObserverIntegrator,
    ObserverKind, Outputs, OwnInputs, Params,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The large controller's slots.
const CAPACITY: usize = 40;
/// Where the large controller holds the small one's neighbours 0, 1, 2, 3.
const PLACES: [usize; 4] = [0, 1, 7, 23];

fn kinds() -> Vec<Params> {
    let mut all = Vec::new();
    for formation in [Formation::Parallel, Formation::Circular] {
        for (use_observer, kind, integrator) in [
            (false, ObserverKind::Thesis, ObserverIntegrator::Exact),
            (true, ObserverKind::Thesis, ObserverIntegrator::Exact),
            (true, ObserverKind::Thesis, ObserverIntegrator::Euler),
            (
                true,
                ObserverKind::OwnTurnFeedForward,
                ObserverIntegrator::Exact,
            ),
            (true, ObserverKind::Ekf, ObserverIntegrator::Exact),
        ] {
            all.push(Params {
                formation,
                use_observer,
                observer_kind: kind,
                observer_integrator: integrator,
                gain_schedule: formation == Formation::Parallel && use_observer,
                ..Params::default()
            });
        }
    }
    all
}

/// The small controller's inputs at step `n`: neighbours on slow circles, each lost for a
/// while now and then.
fn small_inputs(rng: &mut ChaCha8Rng, n: usize) -> Inputs {
    let t = n as f64 * 0.05;
    let neighbours = (0..PLACES.len())
        .map(|j| {
            let phase = j as f64 * 1.3;
            NeighbourInputs {
                x: 3.0 * (0.2 * t + phase).cos() + rng.random_range(-0.01..0.01),
                y: 3.0 * (0.2 * t + phase).sin() + rng.random_range(-0.01..0.01),
                course: (0.2 * t + phase + 1.5).rem_euclid(std::f64::consts::TAU) - 3.0,
                valid: rng.random_range(0.0..1.0) > 0.15,
            }
        })
        .collect();
    Inputs {
        own: OwnInputs {
            x: 0.5 * t.sin(),
            y: 0.1 * t,
            course: 0.3 * (0.7 * t).sin(),
            speed: 1.0 + 0.1 * (0.3 * t).cos(),
            turn_rate: 0.21 * (0.7 * t).cos(),
            depth: 1.0 + 0.05 * t.sin(),
        },
        neighbours,
    }
}

/// The same neighbours in the large controller's slots `PLACES`; the others invalid, with
/// values in them that must not matter.
fn spread(small: &Inputs) -> Inputs {
    let mut neighbours = vec![
        NeighbourInputs {
            x: 99.0,
            y: -99.0,
            course: 1.0,
            valid: false,
        };
        CAPACITY
    ];
    for (j, &place) in PLACES.iter().enumerate() {
        neighbours[place] = small.neighbours[j];
    }
    Inputs {
        own: small.own,
        neighbours,
    }
}

fn scalars(o: &Outputs) -> [u64; 6] {
    [
        o.turn_rate_cmd,
        o.steer_cmd,
        o.elevator_cmd,
        o.thrust_cmd,
        o.order_estimate,
        o.k_effective,
    ]
    .map(f64::to_bits)
}

fn neighbour_bits(o: &Outputs, j: usize) -> [u64; 5] {
    let n = &o.neighbours[j];
    [n.rel_course, n.est_x, n.est_y, n.est_s, n.est_v].map(f64::to_bits)
}

/// Steps the small controller and two large ones (one finds the slots in use itself, one is
/// told a bound) through `steps` samples and compares every output bit.
fn compare(params: &Params, seed: u64, steps: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut small = Controller::new(params.clone(), PLACES.len()).expect("valid parameters");
    let mut found = Controller::new(params.clone(), CAPACITY).expect("valid parameters");
    let mut told = Controller::new(params.clone(), CAPACITY).expect("valid parameters");
    let mut visited = Controller::new(params.clone(), CAPACITY).expect("valid parameters");
    // Reused from step to step, as the FMU does: stale values must not leak.
    let (mut out_small, mut out_found, mut out_told) =
        (Outputs::default(), Outputs::default(), Outputs::default());
    // Two buffers used in turn, as the FMU does, holding NaN where nothing is written.
    let poisoned = Outputs {
        neighbours: vec![
            NeighbourOutputs {
                rel_course: f64::NAN,
                est_x: f64::NAN,
                est_y: f64::NAN,
                est_s: f64::NAN,
                est_v: f64::NAN,
            };
            CAPACITY
        ],
        ..Outputs::default()
    };
    let mut out_visited = [poisoned.clone(), poisoned];
    let mut bound_before = 0;
    for n in 0..steps {
        let inputs = small_inputs(&mut rng, n);
        let large = spread(&inputs);
        let t = n as f64 * 0.05;
        small.step_into(t, &inputs, &mut out_small);
        found.step_into(t, &large, &mut out_found);
        // A bound past the last valid slot, as a master that once used more slots gives.
        let bound = PLACES[3] + 1 + n % 5;
        told.step_into_in_use(t, &large, bound, &mut out_told);
        let out = &mut out_visited[n % 2];
        visited.step_into_visited(t, &large, bound, out);
        assert_eq!(scalars(out), scalars(&out_small), "{params:?} step {n}");
        let visits = bound.max(bound_before);
        for slot in 0..CAPACITY {
            let bits = neighbour_bits(out, slot);
            if let Some(j) = PLACES.iter().position(|&p| p == slot) {
                assert_eq!(bits, neighbour_bits(&out_small, j), "visited, slot {slot}");
            } else if slot < visits {
                assert_eq!(bits, [0; 5], "visited and unused, slot {slot}, step {n}");
            } else if n < 2 {
                // Never visited in this buffer: left as it was.
                assert!(
                    bits.iter().all(|&b| f64::from_bits(b).is_nan()),
                    "slot {slot}"
                );
            }
        }
        bound_before = bound;
        for out in [&out_found, &out_told] {
            assert_eq!(scalars(out), scalars(&out_small), "{params:?} step {n}");
            assert_eq!(out.neighbours.len(), CAPACITY);
            for (j, &place) in PLACES.iter().enumerate() {
                assert_eq!(
                    neighbour_bits(out, place),
                    neighbour_bits(&out_small, j),
                    "{params:?} step {n}, neighbour {j} in slot {place}"
                );
            }
            for slot in (0..CAPACITY).filter(|s| !PLACES.contains(s)) {
                assert_eq!(neighbour_bits(out, slot), [0; 5], "unused slot {slot}");
            }
        }
    }
    // The state taken from the skipping controller restores into one that continues alike.
    let mut bytes = Vec::new();
    found.serialize_state(&mut bytes);
    let mut restored = Controller::new(params.clone(), CAPACITY).expect("valid parameters");
    restored.restore_state(&bytes).expect("its own state");
    let mut told_bytes = Vec::new();
    told.serialize_state(&mut told_bytes);
    assert_eq!(
        bytes, told_bytes,
        "the two large controllers hold the same state"
    );
    let mut visited_bytes = Vec::new();
    visited.serialize_state(&mut visited_bytes);
    assert_eq!(
        bytes, visited_bytes,
        "and so does the one writing what it visits"
    );
    for n in steps..steps + 40 {
        let inputs = small_inputs(&mut rng, n);
        let large = spread(&inputs);
        let t = n as f64 * 0.05;
        small.step_into(t, &inputs, &mut out_small);
        restored.step_into(t, &large, &mut out_found);
        assert_eq!(
            scalars(&out_found),
            scalars(&out_small),
            "restored, step {n}"
        );
        for (j, &place) in PLACES.iter().enumerate() {
            assert_eq!(
                neighbour_bits(&out_found, place),
                neighbour_bits(&out_small, j)
            );
        }
    }
}

#[test]
fn unused_slots_change_no_output_bit() {
    for (i, params) in kinds().iter().enumerate() {
        compare(params, 7 + i as u64, 400);
    }
}

/// A neighbour that leaves the last slot in use and comes back: the slots it left are
/// visited until its estimate is dropped, and it is reacquired afresh.
#[test]
fn the_last_slot_can_leave_and_come_back() {
    let params = Params {
        use_observer: true,
        ..Params::default()
    };
    let mut small = Controller::new(params.clone(), PLACES.len()).expect("valid parameters");
    let mut large = Controller::new(params, CAPACITY).expect("valid parameters");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in 0..200 {
        let mut inputs = small_inputs(&mut rng, n);
        inputs.neighbours[3].valid = !(60..90).contains(&n);
        let t = n as f64 * 0.05;
        let a = small.step(t, &inputs);
        let b = large.step(t, &spread(&inputs));
        assert_eq!(scalars(&a), scalars(&b), "step {n}");
        assert_eq!(
            neighbour_bits(&b, PLACES[3]),
            neighbour_bits(&a, 3),
            "step {n}"
        );
        let expected = (0..PLACES.len())
            .rev()
            .find(|&j| inputs.neighbours[j].valid)
            .map_or(0, |j| PLACES[j] + 1);
        assert_eq!(large.in_use(), expected, "step {n}");
    }
}
