//! Parameters (defaults, refusals, warnings), repeated calls, odd inputs (in `Controller`
//! and through the FMU's C API), and the state save and restore of `Controller`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod control_support;
mod robust_support;
use control_support::*;
use controller_fmu::control::{
    Controller, Formation, Inputs, ObserverIntegrator, ObserverKind, OwnInputs, Params,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A repeated call at the same time with the same inputs changes nothing: the same outputs,
/// and the same future as without the repetition.
#[test]
fn repeated_call_is_harmless() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let samples = random_inputs(&mut rng, 3);
    for params in all_configs() {
        let mut once = Controller::new(params.clone(), 3).unwrap();
        let mut twice = Controller::new(params.clone(), 3).unwrap();
        for (n, inputs) in samples.iter().enumerate() {
            let t = 0.05 * n as f64;
            let a = once.step(t, inputs);
            let b1 = twice.step(t, inputs);
            let b2 = twice.step(t, inputs);
            assert_eq!(a, b1);
            assert_eq!(a, b2, "{params:?} step {n}");
        }
    }
}

/// Save after some steps, restore into a fresh controller: the same future outputs.
#[test]
fn state_round_trip_reproduces_the_future() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let samples = random_inputs(&mut rng, 4);
    for params in all_configs() {
        let mut a = Controller::new(params.clone(), 4).unwrap();
        for (n, inputs) in samples[..12].iter().enumerate() {
            a.step(0.05 * n as f64, inputs);
        }
        let mut bytes = vec![0xAA]; // appends after what is there
        a.serialize_state(&mut bytes);
        let mut b = Controller::new(params.clone(), 4).unwrap();
        b.step(99.0, &samples[0]); // some other history, overwritten by the restore
        assert_eq!(b.restore_state(&bytes[1..]), Ok(bytes.len() - 1));
        for (n, inputs) in samples.iter().enumerate().skip(12) {
            let t = 0.05 * n as f64;
            assert_eq!(a.step(t, inputs), b.step(t, inputs), "{params:?} step {n}");
        }
        // A fresh controller's state also round-trips (no previous sample).
        let fresh = Controller::new(params.clone(), 4).unwrap();
        let mut bytes = Vec::new();
        fresh.serialize_state(&mut bytes);
        let mut c = Controller::new(params.clone(), 4).unwrap();
        c.step(1.0, &samples[3]);
        c.restore_state(&bytes).unwrap();
        let mut d = Controller::new(params, 4).unwrap();
        assert_eq!(c.step(0.0, &samples[5]), d.step(0.0, &samples[5]));
    }
}

#[test]
fn garbage_state_is_refused_and_leaves_the_controller_alone() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let samples = random_inputs(&mut rng, 2);
    let params = Params {
        use_observer: true,
        ..Params::default()
    };
    let mut a = Controller::new(params.clone(), 2).unwrap();
    for (n, inputs) in samples[..5].iter().enumerate() {
        a.step(0.05 * n as f64, inputs);
    }
    let mut good = Vec::new();
    a.serialize_state(&mut good);
    let mut reference = a.clone();
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (Vec::new(), "truncated"),
        (good[..good.len() - 1].to_vec(), "truncated"),
        (b"XXXX".iter().chain(&good[4..]).copied().collect(), "magic"),
    ];
    let mut bad_version = good.clone();
    bad_version[4] = 9;
    cases.push((bad_version, "version"));
    let mut bad_bool = good.clone();
    bad_bool[10] = 7; // has_previous
    cases.push((bad_bool, "0 or 1"));
    let mut nan = good.clone();
    nan[11..19].copy_from_slice(&f64::NAN.to_le_bytes()); // previous time
    cases.push((nan, "not finite"));
    for (bytes, why) in &cases {
        let err = a.restore_state(bytes).unwrap_err();
        assert!(err.to_string().contains(why), "{why}: {err}");
    }
    let mut other = Controller::new(params, 3).unwrap();
    assert!(other
        .restore_state(&good)
        .unwrap_err()
        .to_string()
        .contains("neighbours"));
    // a is unchanged by the failed restores.
    for (n, inputs) in samples.iter().enumerate().skip(5) {
        let t = 0.05 * n as f64;
        assert_eq!(a.step(t, inputs), reference.step(t, inputs));
    }
}

/// The control crate itself takes whatever it is given without panicking (the FMU refuses
/// non-finite numbers before they reach it: next test).
#[test]
fn the_controller_never_panics_on_odd_inputs() {
    let params = Params {
        use_observer: true,
        ..Params::default()
    };
    let mut c = Controller::new(params, 3).unwrap();
    let odd = Inputs {
        own: OwnInputs {
            x: f64::NAN,
            speed: f64::INFINITY,
            ..Default::default()
        },
        neighbours: vec![nbr(f64::NAN, 0.0, f64::NEG_INFINITY)], // fewer than the capacity
    };
    let out = c.step(0.0, &odd);
    assert_eq!(out.neighbours.len(), 3);
    c.step(f64::NAN, &odd);
    c.step(-1.0, &odd);
    let too_many = Inputs {
        own: own(0.0, 0.0, 0.0, 1.0, 0.0),
        neighbours: vec![nbr(1.0, 1.0, 0.0); 5],
    };
    let out = c.step(0.05, &too_many);
    assert_eq!(out.neighbours.len(), 3);
    let mut bytes = Vec::new();
    c.serialize_state(&mut bytes);
    c.reset();
    let mut fresh = Controller::new(c.params().clone(), 3).unwrap();
    assert_eq!(c.step(0.0, &too_many), fresh.step(0.0, &too_many));
}

/// NaN and infinite inputs through the FMU's C API, after some steps with the observer:
/// fmi2SetReal answers fmi2Error with one error line that names the variable and the value;
/// the refusal is all or nothing (a good value in the same call is not taken either); the
/// instance does not enter the error state (the next fmi2DoStep is fmi2OK); and the FMU
/// state it serializes afterwards is byte for byte the one before, so the refused values
/// changed nothing a future step depends on.
#[test]
fn the_fmu_refuses_non_finite_inputs_by_name_and_keeps_its_state() {
    use controller_fmu::fmi2;
    use fmi::{fmi2False, fmi2Status, fmi2True};
    use robust_support::{output_vrs, table, vr, Host};
    let h = 0.05;
    let mut host = Host::new("odd inputs", false);
    let set = |host: &Host, names: &[&str], values: &[f64]| {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        // SAFETY: a live instance, arrays of vrs.len() elements.
        unsafe { fmi2::fmi2SetReal(host.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    };
    let outputs = |host: &Host| {
        let vrs = output_vrs();
        let mut values = vec![0.0; vrs.len()];
        // SAFETY: a live instance, arrays of vrs.len() elements.
        let s = unsafe { fmi2::fmi2GetReal(host.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(s, fmi2Status::OK);
        values
    };
    // SAFETY: a live instance; arrays of one element.
    unsafe {
        fmi2::fmi2SetBoolean(host.c, &vr("use_observer"), 1, &fmi2True);
        fmi2::fmi2SetupExperiment(host.c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        fmi2::fmi2EnterInitializationMode(host.c);
        assert_eq!(fmi2::fmi2ExitInitializationMode(host.c), fmi2Status::OK);
        fmi2::fmi2SetBoolean(host.c, &vr("nbr[1].valid"), 1, &fmi2True);
    }
    let own = ["x", "y", "course", "speed", "turn_rate", "depth"];
    let nbr = ["nbr[1].x", "nbr[1].y", "nbr[1].course"];
    for n in 0..20 {
        let t = n as f64 * h;
        let s = set(&host, &own, &[t, 0.1 * t, 0.2, 1.0, 0.05, 1.5]);
        assert_eq!(s, fmi2Status::OK);
        assert_eq!(set(&host, &nbr, &[3.0 + t, 1.0, 0.4]), fmi2Status::OK);
        // SAFETY: a live instance.
        assert_eq!(
            unsafe { fmi2::fmi2DoStep(host.c, t, h, fmi2True) },
            fmi2Status::OK
        );
    }
    assert!(host.log().is_empty(), "{:?}", host.log());
    let before = host.state_bytes();
    let outputs_before = outputs(&host);

    // Every neighbour slot of the default FMU (15: a group of 16).
    let slots = (1..).take_while(|j| table().by_name(&format!("nbr[{j}].x")).is_some());
    let names: Vec<String> = own
        .iter()
        .map(|n| n.to_string())
        .chain(slots.flat_map(|j| ["x", "y", "course"].map(|f| format!("nbr[{j}].{f}"))))
        .chain(["K".to_string()]) // a tunable parameter is refused the same way
        .collect();
    assert_eq!(names.len(), own.len() + 3 * 15 + 1, "{names:?}");
    for name in &names {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            // Alone, and after a good value in the same call.
            for call in [vec![name.as_str()], vec!["x", name.as_str()]] {
                let mut values = vec![bad; call.len()];
                values[0] = if call.len() == 2 { 123.0 } else { bad };
                let s = set(&host, &call, &values);
                let log = host.log();
                assert_eq!(s, fmi2Status::Error, "{name} = {bad}: {log:?}");
                let want = format!("fmi2SetReal: {name} = {bad} refused: not a finite number");
                assert!(
                    log.len() == 1
                        && log[0].status == fmi2Status::Error.0
                        && log[0].message == want,
                    "{name} = {bad}: {log:?}"
                );
            }
        }
    }
    assert_eq!(
        host.state_bytes(),
        before,
        "a refused value changed the state"
    );
    assert_eq!(outputs(&host), outputs_before);

    // Still stepping (no error state), and the same future as a twin restored from `before`.
    let mut twin = Host::new("twin", false);
    let mut state = std::ptr::null_mut();
    // SAFETY: live instances, the buffer `before`, a pointer to a local.
    unsafe {
        let s = fmi2::fmi2DeSerializeFMUstate(
            twin.c,
            before.as_ptr() as *const _,
            before.len(),
            &mut state,
        );
        assert_eq!(s, fmi2Status::OK, "{:?}", twin.log());
        assert_eq!(fmi2::fmi2SetFMUstate(twin.c, state), fmi2Status::OK);
        assert_eq!(fmi2::fmi2FreeFMUstate(twin.c, &mut state), fmi2Status::OK);
    }
    let t = 20.0 * h;
    for host in [&host, &twin] {
        // SAFETY: a live instance.
        let s = unsafe { fmi2::fmi2DoStep(host.c, t, h, fmi2True) };
        assert_eq!(s, fmi2Status::OK);
    }
    assert_eq!(outputs(&host), outputs(&twin));
    assert!(host.log().is_empty() && twin.log().is_empty());
}

#[test]
fn defaults_are_the_thesis_values() {
    let p = Params::default();
    assert_eq!(
        (p.k, p.kp, p.omega0, p.k1, p.k2),
        (-1.0, 1.0, 0.25, 10.0, 100.0)
    );
    assert_eq!(p.formation, Formation::Parallel);
    assert!(!p.use_observer && !p.gain_schedule);
    assert_eq!(p.observer_integrator, ObserverIntegrator::Exact);
    assert_eq!(p.observer_kind, ObserverKind::Thesis);
    assert_eq!((p.schedule_slope, p.schedule_offset), (9.99, -10.0));
    assert_eq!((p.thrust, p.turn_rate_limit), (0.1, 10.0));
    assert!(
        p.depth_kp > 0.0 && p.depth_ki > 0.0 && p.elevator_limit > 0.0 && p.elevator_limit <= 1.0
    );
    assert!(p.validate().is_ok() && p.warnings().is_empty());
}

#[test]
fn bad_parameters_are_named() {
    let base = Params::default();
    let cases: Vec<(Params, &str)> = vec![
        (
            Params {
                k: f64::NAN,
                ..base.clone()
            },
            "K",
        ),
        (
            Params {
                kp: 0.0,
                ..base.clone()
            },
            "Kp",
        ),
        (
            Params {
                omega0: 0.0,
                ..base.clone()
            },
            "omega0",
        ),
        (
            Params {
                omega0: f64::INFINITY,
                ..base.clone()
            },
            "omega0",
        ),
        (
            Params {
                k1: -1.0,
                ..base.clone()
            },
            "K1",
        ),
        (
            Params {
                k2: 0.0,
                ..base.clone()
            },
            "K2",
        ),
        (
            Params {
                schedule_slope: f64::NAN,
                ..base.clone()
            },
            "schedule_slope",
        ),
        (
            Params {
                schedule_offset: f64::NEG_INFINITY,
                ..base.clone()
            },
            "schedule_offset",
        ),
        (
            Params {
                depth_setpoint: f64::NAN,
                ..base.clone()
            },
            "depth_setpoint",
        ),
        (
            Params {
                depth_kp: -0.1,
                ..base.clone()
            },
            "depth_kp",
        ),
        (
            Params {
                depth_ki: f64::NAN,
                ..base.clone()
            },
            "depth_ki",
        ),
        (
            Params {
                elevator_limit: 1.5,
                ..base.clone()
            },
            "elevator_limit",
        ),
        (
            Params {
                elevator_limit: 0.0,
                ..base.clone()
            },
            "elevator_limit",
        ),
        (
            Params {
                thrust: 1.01,
                ..base.clone()
            },
            "thrust",
        ),
        (
            Params {
                thrust: -0.01,
                ..base.clone()
            },
            "thrust",
        ),
        (
            Params {
                turn_rate_limit: 0.0,
                ..base.clone()
            },
            "turn_rate_limit",
        ),
    ];
    for (params, name) in cases {
        let err = params.validate().unwrap_err();
        assert_eq!(err.name, name, "{}", err.message);
        assert!(err.message.contains(name));
        assert_eq!(Controller::new(params.clone(), 2).unwrap_err(), err);
        let mut c = Controller::new(base.clone(), 2).unwrap();
        assert_eq!(c.set_params(params).unwrap_err(), err);
        assert_eq!(c.params(), &base);
    }
}

#[test]
fn circular_with_non_positive_k_warns() {
    let p = Params {
        formation: Formation::Circular,
        ..Params::default()
    };
    let warnings = p.warnings();
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].contains("K = -1") && warnings[0].contains("Theorem 2"));
    assert!(p.validate().is_ok());
    let p = Params {
        formation: Formation::Circular,
        k: 1.0,
        ..Params::default()
    };
    assert!(p.warnings().is_empty());
    let p = Params {
        formation: Formation::Circular,
        k: 1.0,
        gain_schedule: true,
        ..Params::default()
    };
    assert!(p.warnings()[0].contains("gain_schedule"));
}

/// `step_into` with one `Outputs` kept from step to step (as the harness's native bank keeps
/// it), started full of other numbers, gives what `step` gives, for every configuration,
/// neighbours dropping out and coming back included.
#[test]
fn step_into_reused_outputs_equals_step() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let samples = random_inputs(&mut rng, 5);
    for params in all_configs() {
        let mut fresh = Controller::new(params.clone(), 5).unwrap();
        let mut reused = Controller::new(params.clone(), 5).unwrap();
        let mut outputs = fresh.step(7.0, &samples[samples.len() - 1]);
        outputs.turn_rate_cmd = f64::NAN;
        outputs.neighbours.truncate(2);
        fresh = Controller::new(params.clone(), 5).unwrap();
        for (n, inputs) in samples.iter().enumerate() {
            let t = 0.05 * n as f64;
            let a = fresh.step(t, inputs);
            reused.step_into(t, inputs, &mut outputs);
            assert_eq!(a, outputs, "{params:?} step {n}");
        }
    }
}
