//! The safe instance API on the Feedthrough FMU: the call sequence, typed get/set by value
//! reference and by name, errors carrying the FMU's log, FMU states, threads.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;

use fmi::{fmi2Status, fmi2StatusKind};
use harness::fmu::{Fmu, FmuError, Instance, LogEcho, Value};
use importer_support::{feedthrough_fmu, pack_variant};

// Value references of the Feedthrough FMU.
const FIXED: u32 = 1;
const TUNABLE: u32 = 2;
const CONT_IN: u32 = 3;
const CONT_OUT: u32 = 4;
const INT_IN: u32 = 7;
const INT_OUT: u32 = 8;
const BOOL_IN: u32 = 9;
const BOOL_OUT: u32 = 10;
const SUM: u32 = 11;

fn initialized(fmu: &Fmu, name: &str) -> Instance {
    let mut i = fmu.instantiate(name, false).unwrap();
    i.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn real(i: &mut Instance, vr: u32) -> f64 {
    let mut x = [f64::NAN];
    i.get_real(&[vr], &mut x).unwrap();
    x[0]
}

#[test]
fn outputs_take_the_inputs_at_the_left_end_of_each_step() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let mut i = fmu.instantiate("left_end", false).unwrap();
    i.setup_experiment(Some(1e-6), 0.0, None).unwrap();
    i.set_real(&[FIXED], &[2.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set_real(&[CONT_IN, TUNABLE], &[1.5, 0.25]).unwrap();
    i.set_integer(&[INT_IN], &[-3]).unwrap();
    i.set_boolean(&[BOOL_IN], &[true]).unwrap();
    i.exit_initialization_mode().unwrap();
    assert_eq!(real(&mut i, CONT_OUT), 1.5);
    assert_eq!(real(&mut i, SUM), 2.25);

    i.set_real(&[CONT_IN], &[7.0]).unwrap();
    i.set_integer(&[INT_IN], &[9]).unwrap();
    i.set_boolean(&[BOOL_IN], &[false]).unwrap();
    assert_eq!(
        real(&mut i, CONT_OUT),
        1.5,
        "no step yet: the output is still the old input"
    );
    assert_eq!(i.do_step(0.0, 0.5, true).unwrap(), fmi2Status::OK);
    let (mut ints, mut bools) = ([0; 2], [true; 2]);
    i.get_integer(&[INT_IN, INT_OUT], &mut ints).unwrap();
    i.get_boolean(&[BOOL_IN, BOOL_OUT], &mut bools).unwrap();
    assert_eq!(
        (real(&mut i, CONT_OUT), ints, bools),
        (7.0, [9, 9], [false, false])
    );
    i.terminate().unwrap();
}

#[test]
fn values_by_name_are_typed() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let mut i = initialized(&fmu, "by_name");
    i.set_value("Int32_input", &Value::Integer(12)).unwrap();
    i.set_value("Float64_tunable_parameter", &Value::Real(-1.0))
        .unwrap();
    i.do_step(0.0, 0.1, true).unwrap();
    assert_eq!(i.get_value("Int32_output").unwrap(), Value::Integer(12));
    assert_eq!(
        i.get_value("Float64_parameter_sum").unwrap(),
        Value::Real(-1.0)
    );
    assert_eq!(
        i.get_value("Boolean_output").unwrap(),
        Value::Boolean(false)
    );
    let e = i
        .set_value("Int32_input", &Value::Real(1.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("variable \"Int32_input\" has type Integer; the value 1 does not"),
        "{e}"
    );
    let e = i.get_value("nope").unwrap_err().to_string();
    assert!(e.contains("no variable \"nope\""), "{e}");
    let e = i
        .set_real(&[CONT_IN, TUNABLE], &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 value references but 1 values"), "{e}");
}

#[test]
fn a_failing_call_names_itself_its_status_and_the_fmus_log() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let mut i = initialized(&fmu, "fails");
    i.set_log_echo(LogEcho::Silent);
    let e = i.set_real(&[CONT_OUT], &[1.0]).unwrap_err();
    match &e {
        FmuError::Call {
            call,
            instance,
            status,
            log,
        } => {
            assert_eq!(
                (*call, instance.as_str(), *status),
                ("fmi2SetReal", "fails", fmi2Status::Error)
            );
            assert_eq!(log.len(), 1);
            assert!(
                log[0]
                    .message
                    .contains("Float64_continuous_output is an output"),
                "{}",
                log[0].message
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(
        e.to_string().starts_with(
            "fmi2SetReal of instance \"fails\" failed with fmi2Error; the FMU logged:"
        ),
        "{e}"
    );
    // A call in the wrong state, and one with a stale time: each error has only its own log.
    let e = i.enter_initialization_mode().unwrap_err();
    assert_eq!(e.log().len(), 1);
    assert!(
        e.log()[0]
            .message
            .contains("illegal call sequence: not allowed in state stepComplete"),
        "{e}"
    );
    let e = i.do_step(0.5, 0.1, true).unwrap_err();
    assert_eq!(e.log().len(), 1);
    assert!(
        e.log()[0]
            .message
            .contains("the previous communication point is 0"),
        "{e}"
    );
    // take_log has everything since the last take.
    assert_eq!(i.take_log().len(), 3);
    assert!(i.take_log().is_empty());
}

#[test]
fn debug_logging_reaches_take_log() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let mut i = fmu.instantiate("chatty", true).unwrap();
    i.set_log_echo(LogEcho::Silent);
    i.setup_experiment(None, 0.0, None).unwrap();
    let log = i.take_log();
    let messages: Vec<&str> = log.iter().map(|m| m.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "fmi2Instantiate: without faults",
            "fmi2SetupExperiment: start time 0"
        ]
    );
    assert!(log.iter().all(|m| m.instance == "chatty"
        && m.status == fmi2Status::OK
        && m.category == "logEvents"));
    i.set_debug_logging(false, &[]).unwrap();
    i.enter_initialization_mode().unwrap();
    assert!(i.take_log().is_empty());
    let e = i.set_debug_logging(true, &["noSuchCategory"]).unwrap_err();
    assert!(
        e.to_string()
            .contains("unknown log category \"noSuchCategory\""),
        "{e}"
    );
}

#[test]
fn fmu_states_restore_and_serialize() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let mut i = initialized(&fmu, "states");
    i.set_real(&[CONT_IN], &[1.0]).unwrap();
    i.do_step(0.0, 0.5, true).unwrap();
    let saved = i.get_fmu_state().unwrap();
    let bytes = i.serialize_fmu_state(&saved).unwrap();
    i.set_real(&[CONT_IN], &[2.0]).unwrap();
    i.do_step(0.5, 0.5, false).unwrap();
    assert_eq!(real(&mut i, CONT_OUT), 2.0);
    i.set_fmu_state(&saved).unwrap();
    assert_eq!(real(&mut i, CONT_OUT), 1.0);
    // The restored time is 0.5: a step from 1.0 is refused, one from 0.5 goes.
    i.set_log_echo(LogEcho::Silent);
    assert!(i.do_step(1.0, 0.5, false).is_err());
    i.do_step(0.5, 0.5, false).unwrap();
    assert_eq!(
        real(&mut i, CONT_OUT),
        1.0,
        "the input restored with the state"
    );

    // Into another instance, through bytes.
    let mut j = initialized(&fmu, "other");
    let restored = j.deserialize_fmu_state(&bytes).unwrap();
    j.set_fmu_state(&restored).unwrap();
    assert_eq!(real(&mut j, CONT_OUT), 1.0);
    let e = j.set_fmu_state(&saved).unwrap_err().to_string();
    assert!(e.contains("belongs to instance \"states\""), "{e}");
    j.set_log_echo(LogEcho::Silent);
    let e = j.deserialize_fmu_state(&bytes[1..]).unwrap_err();
    assert_eq!(e.status(), Some(fmi2Status::Error));
    // A state outliving its instance keeps the component alive until it is dropped.
    drop(i);
    drop(saved);
}

#[test]
fn instances_are_send_and_independent() {
    fn assert_send<T: Send>(_: &T) {}
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let mut i = initialized(&fmu, &format!("thread{k}"));
            assert_send(&i);
            std::thread::spawn(move || {
                let mut t = 0.0;
                for n in 0..100 {
                    i.set_real(&[CONT_IN], &[(k * 1000 + n) as f64]).unwrap();
                    i.do_step(t, 0.01, true).unwrap();
                    t += 0.01;
                }
                real(&mut i, CONT_OUT)
            })
        })
        .collect();
    let last: Vec<f64> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(last, [99.0, 1099.0, 2099.0, 3099.0]);
}

#[test]
fn status_queries_after_a_discarded_step() {
    let path = pack_variant(
        "discard_status.fmu",
        None,
        Some("do_step_discard_at = 0.25\n"),
    );
    let fmu = Fmu::open(&path).unwrap();
    let mut i = initialized(&fmu, "discards");
    i.set_log_echo(LogEcho::Silent);
    i.do_step(0.0, 0.2, true).unwrap();
    let e = i.do_step(0.2, 0.2, true).unwrap_err();
    assert_eq!(e.status(), Some(fmi2Status::Discard));
    assert!(i.get_boolean_status(fmi2StatusKind::Terminated).unwrap());
    assert_eq!(
        i.get_real_status(fmi2StatusKind::LastSuccessfulTime)
            .unwrap(),
        0.2
    );
    assert!(
        i.get_status(fmi2StatusKind::DoStepStatus).is_err(),
        "not asynchronous"
    );
}

#[test]
fn an_instantiate_fault_is_an_error_with_the_fmus_message() {
    let path = pack_variant("no_instance.fmu", None, Some("instantiate = fail\n"));
    let fmu = Fmu::open(&path).unwrap();
    let e = fmu.instantiate("refused", false).err().unwrap();
    assert!(matches!(e, FmuError::Instantiate { .. }));
    assert!(
        e.to_string()
            .contains("failing on purpose (instantiate = fail"),
        "{e}"
    );
    // The same library serves a healthy FMU in the same process at the same time.
    let healthy = Fmu::open(feedthrough_fmu()).unwrap();
    initialized(&healthy, "fine");
}
