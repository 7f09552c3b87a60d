//! The scheduler's order, rates, latency and neighbour layout, checked with recording
//! backends (no physics, no controller math: what is checked is who is called when, with
//! what).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use std::cell::RefCell;
use std::rc::Rc;

use controller_fmu::control::{Inputs, NeighbourOutputs, Outputs};
use harness::run::record::{Measurement, Sample, TrueState};
use harness::run::{fly, ControlCommand, ControllerBank, Plant, Schedule};
use harness::scenario::{Rates, VirtualSpec};

#[derive(Clone, Debug, PartialEq)]
enum Event {
    Measure(u64),
    Control(u64),
    Command(usize, ControlCommand),
    Autopilot,
    Step,
}

type Log = Rc<RefCell<Vec<Event>>>;
/// Every control call: (t, h, inputs).
type Calls = Vec<(f64, f64, Vec<Inputs>)>;

const PHYSICS: u32 = 200;

fn tick_of(t: f64) -> u64 {
    let ticks = t * f64::from(PHYSICS);
    assert!(
        (ticks - ticks.round()).abs() < 1e-9,
        "time {t} is not on the tick grid"
    );
    // The loop computes t = tick / 200 by one division: check that exactly.
    let tick = ticks.round() as u64;
    assert_eq!(t, tick as f64 / f64::from(PHYSICS));
    tick
}

struct MockPlant {
    n: usize,
    steps: u64,
    log: Log,
    fail_at_step: Option<u64>,
}

impl Plant for MockPlant {
    fn vehicles(&self) -> usize {
        self.n
    }
    fn truth(&self, k: usize) -> TrueState {
        TrueState {
            x: k as f64,
            y: self.steps as f64,
            course: 0.1 * k as f64,
            speed: 1.0,
            ..Default::default()
        }
    }
    fn measure(&mut self, t: f64) -> Vec<Measurement> {
        self.log.borrow_mut().push(Event::Measure(tick_of(t)));
        (0..self.n)
            .map(|k| Measurement {
                valid: k != 2,
                x: 10.0 * k as f64,
                y: t,
                course: k as f64,
                speed: 1.0,
                ..Default::default()
            })
            .collect()
    }
    fn command(&mut self, k: usize, c: &ControlCommand) {
        self.log.borrow_mut().push(Event::Command(k, *c));
    }
    fn autopilot(&mut self) {
        self.log.borrow_mut().push(Event::Autopilot);
    }
    fn step(&mut self) -> Result<(), harness::run::StepError> {
        if Some(self.steps) == self.fail_at_step {
            return Err("plant fault: the hull left the water".into());
        }
        self.steps += 1;
        self.log.borrow_mut().push(Event::Step);
        Ok(())
    }
}

struct MockBank {
    log: Log,
    inputs: Rc<RefCell<Calls>>,
}

impl ControllerBank for MockBank {
    fn backend(&self) -> &'static str {
        "mock"
    }
    fn capacity(&self) -> usize {
        6
    }
    fn step(
        &mut self,
        t: f64,
        h: f64,
        inputs: &[Inputs],
        outputs: &mut [Outputs],
    ) -> Result<(), harness::run::StepError> {
        self.log.borrow_mut().push(Event::Control(tick_of(t)));
        self.inputs.borrow_mut().push((t, h, inputs.to_vec()));
        assert_eq!(outputs.len(), inputs.len());
        // The command encodes the sample time: turn_rate_cmd = t, thrust = vehicle index.
        for (k, out) in outputs.iter_mut().enumerate() {
            *out = Outputs {
                turn_rate_cmd: t,
                thrust_cmd: k as f64,
                neighbours: vec![
                    NeighbourOutputs {
                        est_x: 7.0,
                        ..Default::default()
                    };
                    6
                ],
                ..Default::default()
            };
        }
        Ok(())
    }
}

fn schedule(latency: u32, total_ticks: u64) -> Schedule {
    Schedule {
        rates: Rates {
            physics_hz: PHYSICS,
            autopilot_hz: 50,
            control_hz: 20,
            mocap_hz: 20,
            log_hz: 10,
        },
        total_ticks,
        latency,
        neutral: vec![
            ControlCommand {
                thrust_cmd: 0.5,
                ..Default::default()
            };
            3
        ],
        virtual_vehicles: vec![VirtualSpec::Straight {
            x: 1.0,
            y: 2.0,
            course: 0.0,
            speed: 2.0,
        }],
        neighbour_log_hz: None,
        neighbour_rows: Vec::new(),
    }
}

fn run(
    latency: u32,
    total_ticks: u64,
    fail_at_step: Option<u64>,
) -> (
    Vec<Event>,
    Vec<Sample>,
    Calls,
    Result<(), harness::run::LoopError>,
) {
    let log: Log = Rc::default();
    let inputs = Rc::default();
    let mut plant = MockPlant {
        n: 3,
        steps: 0,
        log: log.clone(),
        fail_at_step,
    };
    let mut bank = MockBank {
        log: log.clone(),
        inputs: Rc::clone(&inputs),
    };
    let mut samples = Vec::new();
    let result = fly(
        &mut plant,
        &mut bank,
        &schedule(latency, total_ticks),
        &mut |s| {
            samples.push(s.clone());
            Ok(())
        },
        &mut |_| {},
    );
    let events = log.borrow().clone();
    let inputs = inputs.borrow().clone();
    (events, samples, inputs, result)
}

#[test]
fn order_inside_a_tick_and_rates() {
    // 1 s at 200 Hz.
    let (events, samples, inputs, result) = run(0, 200, None);
    result.unwrap();
    let count = |f: &dyn Fn(&Event) -> bool| events.iter().filter(|e| f(e)).count();
    assert_eq!(count(&|e| *e == Event::Step), 200);
    // Motion capture at 20 Hz including t = 1; controllers at 20 Hz, not at the final tick.
    assert_eq!(count(&|e| matches!(e, Event::Measure(_))), 21);
    assert_eq!(count(&|e| matches!(e, Event::Control(_))), 20);
    assert_eq!(count(&|e| *e == Event::Autopilot), 50);
    // Each control tick: measure, control, the three commands, autopilot, then the step.
    let first_control = events
        .iter()
        .position(|e| *e == Event::Control(40))
        .unwrap();
    assert_eq!(events[first_control - 1], Event::Measure(40));
    for k in 0..3 {
        assert!(matches!(events[first_control + 1 + k], Event::Command(v, _) if v == k));
    }
    assert_eq!(events[first_control + 4], Event::Autopilot);
    assert_eq!(events[first_control + 5], Event::Step);
    // Control times and period come from the tick counter: t = 10 n / 200, h = 0.05 exactly.
    for (n, (t, h, _)) in inputs.iter().enumerate() {
        assert_eq!(*t, (10 * n) as f64 / 200.0);
        assert_eq!(*h, 10.0 / 200.0);
    }
    // Logged at 10 Hz from 0 to 1 s inclusive, each with 3 controlled + 1 virtual rows.
    let times: Vec<f64> = samples.iter().map(|s| s.time).collect();
    assert_eq!(times, (0..=10).map(|i| i as f64 / 10.0).collect::<Vec<_>>());
    assert!(samples
        .iter()
        .all(|s| s.rows.len() == 4 && s.rows[3].is_virtual));
    // The sample at t is taken before the step at t: the plant has made 20 i steps.
    for (i, s) in samples.iter().enumerate() {
        assert_eq!(s.rows[0].truth.y, (20 * i) as f64);
    }
}

#[test]
fn neighbour_slots_in_index_order_then_virtual_then_empty() {
    let (_, samples, inputs, _) = run(0, 20, None);
    let (t, _, at0) = &inputs[0];
    assert_eq!(*t, 0.0);
    // Vehicle 1 sees vehicle 0, vehicle 2 (tracking lost), the virtual one, then 3 empty.
    let nb = &at0[1].neighbours;
    assert_eq!(nb.len(), 6);
    assert_eq!((nb[0].x, nb[0].course, nb[0].valid), (0.0, 0.0, true));
    assert_eq!((nb[1].x, nb[1].course, nb[1].valid), (20.0, 2.0, false));
    assert_eq!((nb[2].x, nb[2].y, nb[2].valid), (1.0, 2.0, true));
    assert!(nb[3..].iter().all(|n| !n.valid));
    assert_eq!((at0[1].own.x, at0[1].own.course), (10.0, 1.0));
    // The log maps slots back to vehicles; an invalid slot has no estimate.
    let row = &samples[0].rows[1];
    let vehicles: Vec<usize> = row.neighbours.iter().map(|n| n.vehicle).collect();
    assert_eq!(vehicles, vec![0, 2, 3]);
    assert!(row.neighbours[0].estimate.is_some() && row.neighbours[1].estimate.is_none());
    // True relative position of vehicle 0 seen from 1 (course 0.1): rotate (-1, 0) by -0.1.
    let r = row.neighbours[0].truth;
    assert!((r.x + 0.1f64.cos()).abs() < 1e-15 && (r.y - 0.1f64.sin()).abs() < 1e-15);
    // The virtual vehicle moves along x at 2 m/s.
    assert_eq!(inputs[1].2[0].neighbours[2].x, 1.0 + 2.0 * 0.05);
}

#[test]
fn latency_delays_commands_by_whole_control_periods() {
    for latency in [0u32, 1, 3] {
        let (events, _, _, result) = run(latency, 200, None);
        result.unwrap();
        let commands: Vec<ControlCommand> = events
            .iter()
            .filter_map(|e| match e {
                Event::Command(0, c) => Some(*c),
                _ => None,
            })
            .collect();
        assert_eq!(commands.len(), 20);
        for (n, c) in commands.iter().enumerate() {
            if n < latency as usize {
                assert_eq!(
                    *c,
                    ControlCommand {
                        thrust_cmd: 0.5,
                        ..Default::default()
                    },
                    "latency {latency}"
                );
            } else {
                assert_eq!(
                    c.turn_rate_cmd,
                    (10 * (n - latency as usize)) as f64 / 200.0,
                    "latency {latency}"
                );
            }
        }
    }
}

#[test]
fn a_plant_fault_stops_the_run_at_its_time_after_logging() {
    let (_, samples, _, result) = run(0, 200, Some(70));
    let e = result.unwrap_err();
    assert_eq!(e.time, 70.0 / 200.0);
    assert!(e.message.contains("hull"));
    // Samples at 0, 0.1, 0.2, 0.3 were delivered before the fault.
    assert_eq!(samples.len(), 4);
}

#[test]
fn too_few_neighbour_slots_is_an_error_naming_the_fix() {
    struct Small;
    impl ControllerBank for Small {
        fn backend(&self) -> &'static str {
            "small"
        }
        fn capacity(&self) -> usize {
            2
        }
        fn step(
            &mut self,
            _: f64,
            _: f64,
            _: &[Inputs],
            _: &mut [Outputs],
        ) -> Result<(), harness::run::StepError> {
            unreachable!()
        }
    }
    let mut plant = MockPlant {
        n: 3,
        steps: 0,
        log: Rc::default(),
        fail_at_step: None,
    };
    let e = fly(
        &mut plant,
        &mut Small,
        &schedule(0, 10),
        &mut |_| Ok(()),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.message.contains("--max-vehicles 4"), "{}", e.message);
}

/// The samples of a three-vehicle mock run on `schedule`.
fn samples_of(schedule: &Schedule) -> Vec<Sample> {
    let mut plant = MockPlant {
        n: 3,
        steps: 0,
        log: Rc::default(),
        fail_at_step: None,
    };
    let mut bank = MockBank {
        log: Rc::default(),
        inputs: Rc::default(),
    };
    let mut samples = Vec::new();
    fly(
        &mut plant,
        &mut bank,
        schedule,
        &mut |s| {
            samples.push(s.clone());
            Ok(())
        },
        &mut |_| {},
    )
    .unwrap();
    samples
}

#[test]
fn the_neighbour_log_has_its_own_ticks() {
    // Log at 10 Hz, neighbours at 40 Hz over 0.5 s at 200 Hz: a sample every 5 ticks, every
    // fourth of them a log tick.
    let samples = samples_of(&Schedule {
        neighbour_log_hz: Some(40),
        ..schedule(0, 100)
    });
    let ticks: Vec<u64> = samples.iter().map(|s| s.tick).collect();
    assert_eq!(ticks, (0..=20).map(|i| 5 * i).collect::<Vec<_>>());
    assert!(samples.iter().all(|s| s.neighbour_log));
    let logged: Vec<u64> = samples.iter().filter(|s| s.log).map(|s| s.tick).collect();
    assert_eq!(logged, (0..=5).map(|i| 20 * i).collect::<Vec<_>>());
    // Vehicle 1's rows are left out where it has no neighbour rows, except on the neighbour
    // log's ticks; vehicle 0's are always there.
    let sparse = samples_of(&Schedule {
        neighbour_rows: vec![true, false, true],
        ..schedule(0, 100)
    });
    let rows: Vec<(usize, usize)> = sparse
        .iter()
        .map(|s| (s.rows[0].neighbours.len(), s.rows[1].neighbours.len()))
        .collect();
    assert!(rows.iter().all(|&r| r == (3, 0)), "{rows:?}");
    let both = samples_of(&Schedule {
        neighbour_rows: vec![true, false, true],
        neighbour_log_hz: Some(10),
        ..schedule(0, 100)
    });
    assert!(both.iter().all(|s| s.rows[1].neighbours.len() == 3));
    // Without it, only the log ticks, none marked for the neighbour log.
    let plain = samples_of(&schedule(0, 100));
    assert!(plain.iter().all(|s| s.log && !s.neighbour_log));
    assert_eq!(plain.len(), 6);
}
