//! `harness simulate` on the Feedthrough FMU against outputs worked out by hand from fmpy's
//! rules, for an input table with continuous, discrete, Integer, Boolean and tunable columns.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;

use std::path::{Path, PathBuf};

use harness::fmu::Fmu;
use harness::simulate::{
    parse_signals, read_signals, simulate, SimulateError, SimulationOptions, SimulationResult,
    Values,
};
use importer_support::{feedthrough_fmu, pack_variant, scratch};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/simulate_fixtures")
        .join(name)
}

fn reals(r: &SimulationResult, name: &str) -> Vec<f64> {
    match r.column(name) {
        Some(Values::Real(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}
fn integers(r: &SimulationResult, name: &str) -> Vec<i32> {
    match r.column(name) {
        Some(Values::Integer(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}
fn booleans(r: &SimulationResult, name: &str) -> Vec<bool> {
    match r.column(name) {
        Some(Values::Boolean(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}

/// Linear interpolation as fmpy writes it: w0 = (t1 - t) / (t1 - t0), v = w0 v0 + (1 - w0) v1.
fn lerp(t: f64, (t0, v0): (f64, f64), (t1, v1): (f64, f64)) -> f64 {
    let w0 = (t1 - t) / (t1 - t0);
    w0 * v0 + (1.0 - w0) * v1
}

/// The expected columns, one value per communication point.
struct Expected {
    time: Vec<f64>,
    continuous: Vec<f64>,
    discrete: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<bool>,
    sum: Vec<f64>,
}

/// The fixture input, 0 to 2.5 s every 0.4 s, Float64_fixed_parameter = 0.25.
///
/// The table has a repeated time at 1.0 (an event: continuous 2 -> 4, discrete 1 -> 3,
/// Integer 1 -> 2, Boolean false -> true, tunable 0 -> 0.5) and an Integer change at 2.0
/// (2 -> 5). The FMU can vary its step, so the communication points are the regular ones
/// (n * 0.4, multiplied) plus the events 1.0 and 2.0, and the stop time 2.5. Each output at
/// a point is the input applied at the previous point (the step's left end), with the values
/// after the event at 1.0 and 2.0.
fn expected() -> Expected {
    let h = 0.4;
    let time = vec![0.0, h, 2.0 * h, 1.0, 3.0 * h, 4.0 * h, 2.0, 6.0 * h, 2.5];
    // Left ends of the steps that produced each row (the first row: initialization at 0).
    let left = [0.0, 0.0, h, 2.0 * h, 1.0, 3.0 * h, 4.0 * h, 2.0, 6.0 * h];
    let continuous: Vec<f64> = left
        .iter()
        .map(|&t| {
            if t < 1.0 {
                lerp(t, (0.0, 0.0), (1.0, 2.0))
            } else if t == 1.0 {
                4.0 // after the event: the last row at 1.0
            } else if t <= 2.0 {
                lerp(t, (1.0, 4.0), (2.0, 0.0))
            } else {
                0.0 // past the table: hold the last row
            }
        })
        .collect();
    let discrete: Vec<f64> = left
        .iter()
        .map(|&t| if t < 1.0 { 1.0 } else { 3.0 })
        .collect();
    let integer: Vec<i32> = left
        .iter()
        .map(|&t| {
            if t < 1.0 {
                1
            } else if t < 2.0 {
                2
            } else {
                5
            }
        })
        .collect();
    let boolean: Vec<bool> = left.iter().map(|&t| t >= 1.0).collect();
    let sum: Vec<f64> = left
        .iter()
        .map(|&t| 0.25 + if t < 1.0 { 0.0 } else { 0.5 })
        .collect();
    Expected {
        time,
        continuous,
        discrete,
        integer,
        boolean,
        sum,
    }
}

fn options() -> SimulationOptions {
    SimulationOptions {
        stop_time: Some(2.5),
        output_interval: Some(0.4),
        start_values: vec![("Float64_fixed_parameter".into(), "0.25".into())],
        input: Some(read_signals(&fixture("feedthrough_in.csv")).unwrap()),
        ..Default::default()
    }
}

#[test]
fn outputs_equal_the_hand_computed_table() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let r = simulate(&fmu, &options()).unwrap();
    let Expected {
        time,
        continuous,
        discrete,
        integer,
        boolean,
        sum,
    } = expected();
    assert_eq!(r.time, time);
    let names: Vec<&str> = r.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "Float64_continuous_output",
            "Float64_discrete_output",
            "Float64_parameter_sum",
            "Int32_output",
            "Boolean_output"
        ]
    );
    assert_eq!(reals(&r, "Float64_continuous_output"), continuous);
    // A spot check of the arithmetic: the step from 0.4 interpolates 0.4 of the way to 2.
    assert_eq!(continuous[2], 0.8);
    assert_eq!(reals(&r, "Float64_discrete_output"), discrete);
    assert_eq!(integers(&r, "Int32_output"), integer);
    assert_eq!(booleans(&r, "Boolean_output"), boolean);
    assert_eq!(reals(&r, "Float64_parameter_sum"), sum);
}

#[test]
fn the_cli_writes_csv_that_reads_back_to_the_same_table() {
    let out = scratch().join("cli_out.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("simulate")
        .arg(feedthrough_fmu())
        .args([
            "--stop-time",
            "2.5",
            "--output-interval",
            "0.4",
            "--start-value",
            "Float64_fixed_parameter=0.25",
        ])
        .arg("--input-file")
        .arg(fixture("feedthrough_in.csv"))
        .arg("--output-file")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "\"time\",\"Float64_continuous_output\",\"Float64_discrete_output\",\"Float64_parameter_sum\",\"Int32_output\",\"Boolean_output\"");
    assert_eq!(lines.next().unwrap(), "0.0,0.0,1.0,0.25,1,False");
    assert_eq!(
        lines.nth(3).unwrap(),
        "1.2000000000000002,4.0,3.0,0.75,2,True"
    );
    let table = parse_signals(&text).unwrap();
    let Expected {
        time,
        continuous,
        discrete,
        integer,
        boolean,
        sum,
    } = expected();
    assert_eq!(table.time, time, "times round-trip exactly");
    assert_eq!(
        table.column("Float64_continuous_output").unwrap(),
        continuous
    );
    assert_eq!(table.column("Float64_discrete_output").unwrap(), discrete);
    assert_eq!(table.column("Float64_parameter_sum").unwrap(), sum);
    assert_eq!(
        table.column("Int32_output").unwrap(),
        integer.iter().map(|&i| i as f64).collect::<Vec<_>>()
    );
    assert_eq!(
        table.column("Boolean_output").unwrap(),
        boolean.iter().map(|&b| b as u8 as f64).collect::<Vec<_>>()
    );
}

#[test]
fn defaults_come_from_the_default_experiment() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let r = simulate(&fmu, &SimulationOptions::default()).unwrap();
    // 0 to 2 s every 0.1 s, points multiplied: 3 * 0.1 = 0.30000000000000004.
    let time: Vec<f64> = (0..=20).map(|n| n as f64 * 0.1).collect();
    assert_eq!(r.time, time);
    assert_eq!(r.time[3], 0.30000000000000004);
    // No input: every output stays at its input's start value.
    assert!(reals(&r, "Float64_continuous_output")
        .iter()
        .all(|&x| x == 0.0));
    assert!(booleans(&r, "Boolean_output").iter().all(|&b| !b));
}

#[test]
fn a_fixed_step_fmu_ignores_events_and_stops_before_the_stop_time() {
    // The same FMU declaring canHandleVariableCommunicationStepSize="false".
    let src = feedthrough_fmu();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fixed_step.fmu");
    {
        use std::io::{Read, Write};
        let mut zip_in = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
        let mut zip_out = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        for i in 0..zip_in.len() {
            let mut e = zip_in.by_index(i).unwrap();
            let name = e.name().to_owned();
            if e.is_dir() {
                zip_out
                    .add_directory(name, zip::write::SimpleFileOptions::default())
                    .unwrap();
                continue;
            }
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).unwrap();
            if name == "modelDescription.xml" {
                bytes = String::from_utf8(bytes)
                    .unwrap()
                    .replace(
                        "canHandleVariableCommunicationStepSize=\"true\"",
                        "canHandleVariableCommunicationStepSize=\"false\"",
                    )
                    .into_bytes();
            }
            zip_out
                .start_file(name, zip::write::SimpleFileOptions::default())
                .unwrap();
            zip_out.write_all(&bytes).unwrap();
        }
        zip_out.finish().unwrap();
    }
    let fmu = Fmu::open(&path).unwrap();
    let r = simulate(&fmu, &options()).unwrap();
    let h = 0.4;
    assert_eq!(
        r.time,
        [0.0, h, 2.0 * h, 3.0 * h, 4.0 * h, 5.0 * h, 6.0 * h],
        "no 1.0, 2.0 or 2.5"
    );
    // The step from 0.8 now takes the input at 0.8, before the event at 1.0; the one from
    // 1.2 interpolates after it.
    let c = reals(&r, "Float64_continuous_output");
    assert_eq!(c[3], lerp(2.0 * h, (0.0, 0.0), (1.0, 2.0)));
    assert_eq!(c[4], lerp(3.0 * h, (1.0, 4.0), (2.0, 0.0)));
    assert_eq!(integers(&r, "Int32_output"), [1, 1, 1, 1, 2, 2, 5]);
}

#[test]
fn a_step_discarded_with_terminate_ends_at_the_last_successful_time() {
    let path = pack_variant("discard.fmu", None, Some("do_step_discard_at = 0.55\n"));
    let fmu = Fmu::open(&path).unwrap();
    let r = simulate(&fmu, &SimulationOptions::default()).unwrap();
    // Steps of 0.1: the one from 0.5 is discarded; fmpy samples the last successful time again.
    let mut time: Vec<f64> = (0..=5).map(|n| n as f64 * 0.1).collect();
    time.push(0.5);
    assert_eq!(r.time, time);
}

#[test]
fn an_fmu_error_mid_run_keeps_what_was_recorded() {
    let path = pack_variant("error.fmu", None, Some("do_step_error_at = 0.35\n"));
    let fmu = Fmu::open(&path).unwrap();
    match simulate(&fmu, &SimulationOptions::default()) {
        Err(SimulateError::Fmu {
            time,
            partial,
            source,
        }) => {
            assert_eq!(time, 0.30000000000000004);
            assert_eq!(partial.time.len(), 4, "0, 0.1, 0.2, 0.3");
            let text = source.to_string();
            assert!(
                text.contains("fmi2DoStep")
                    && text.contains("fmi2Error")
                    && text.contains("failing on purpose at t = 0.30000000000000004"),
                "{text}"
            );
        }
        other => panic!("{:?}", other.map(|r| r.time)),
    }
    // The CLI writes the partial result and fails naming the FMU and the time.
    let out = scratch().join("partial.csv");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("simulate")
        .arg(&path)
        .arg("--output-file")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("simulation stopped at t = 0.30000000000000004")
            && stderr.contains("error.fmu"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap().lines().count(),
        5,
        "header and 4 rows"
    );
}

#[test]
fn output_variables_are_recorded_in_model_order() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let options = SimulationOptions {
        output_variables: Some(vec![
            "Boolean_output".into(),
            "Float64_tunable_parameter".into(),
            "Int32_input".into(),
        ]),
        start_values: vec![
            ("Int32_input".into(), "-4".into()),
            ("Boolean_input".into(), "TRUE".into()),
            ("Float64_tunable_parameter".into(), "1e-3".into()),
        ],
        stop_time: Some(0.2),
        ..Default::default()
    };
    let r = simulate(&fmu, &options).unwrap();
    let names: Vec<&str> = r.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        ["Float64_tunable_parameter", "Int32_input", "Boolean_output"]
    );
    assert_eq!(reals(&r, "Float64_tunable_parameter"), [0.001; 3]);
    assert_eq!(integers(&r, "Int32_input"), [-4; 3]);
    assert_eq!(booleans(&r, "Boolean_output"), [true; 3]);
}

#[test]
fn bad_options_are_errors_naming_the_problem() {
    let fmu = Fmu::open(feedthrough_fmu()).unwrap();
    let err = |options: SimulationOptions| match simulate(&fmu, &options) {
        Err(SimulateError::Setup(message)) => message.to_string(),
        other => panic!("{:?}", other.map(|r| r.time)),
    };
    let e = err(SimulationOptions {
        start_values: vec![("nope".into(), "1".into())],
        ..Default::default()
    });
    assert!(e.contains("no variable \"nope\""), "{e}");
    let e = err(SimulationOptions {
        start_values: vec![("Boolean_input".into(), "yes".into())],
        ..Default::default()
    });
    assert!(e.contains("\"yes\" is not true or false"), "{e}");
    let e = err(SimulationOptions {
        start_values: vec![("Int32_input".into(), "1.5".into())],
        ..Default::default()
    });
    assert!(e.contains("not a 32-bit integer"), "{e}");
    let e = err(SimulationOptions {
        start_values: vec![("Float64_continuous_output".into(), "1".into())],
        ..Default::default()
    });
    assert!(
        e.contains("could not be set: Float64_continuous_output"),
        "{e}"
    );
    let e = err(SimulationOptions {
        output_variables: Some(vec!["missing".into()]),
        ..Default::default()
    });
    assert!(e.contains("no variable \"missing\" to record"), "{e}");
    let e = err(SimulationOptions {
        stop_time: Some(-1.0),
        ..Default::default()
    });
    assert!(e.contains("before the start time"), "{e}");
    let e = err(SimulationOptions {
        output_interval: Some(0.0),
        ..Default::default()
    });
    assert!(e.contains("must be positive"), "{e}");
}
