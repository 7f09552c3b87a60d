//! An FMU that crashes the process inside an fmi2 call (Feedthrough's `do_step_abort_at` and
//! `do_step_segfault_at` faults) is reported as an error of that FMU: exit status 3, a
//! message naming the FMU file, the instance, the call and the simulated time, the CSV rows
//! recorded before the crash on disk, and the unpacked FMU removed from `$TMPDIR`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;
mod robust_support;

use std::ffi::OsStr;
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;

use importer_support::pack_variant;
use robust_support::Sandbox;

const HEADER: &str = "\"time\",\"Float64_continuous_output\",\"Float64_discrete_output\",\"Float64_parameter_sum\",\"Int32_output\",\"Boolean_output\"";

/// The rows before a crash in the step from t = 0.3: fmpy's grid `n * 0.1` for n = 0..=3
/// (3 * 0.1 is 0.30000000000000004 in binary), no inputs so every output keeps its input's
/// start value 0, and Float64_parameter_sum = 0.25 + 0 from the fixed parameter set to 0.25.
fn rows_before_the_crash() -> Vec<String> {
    (0..=3)
        .map(|n| {
            let t = n as f64 * 0.1;
            let t = if t == t.trunc() {
                format!("{t:.1}")
            } else {
                format!("{t}")
            };
            format!("{t},0.0,0.0,0.25,0,False")
        })
        .collect()
}

/// A Feedthrough that breaks as `faults` (its faults file) says, packed into the sandbox's FMU
/// folder as `name`.
fn faulty_fmu(sandbox: &Sandbox, name: &str, faults: &str) -> PathBuf {
    let fmu = sandbox.fmu(name);
    std::fs::copy(pack_variant(name, None, Some(faults)), &fmu).unwrap();
    fmu
}

fn os(s: &str) -> &OsStr {
    OsStr::new(s)
}

#[test]
fn an_aborting_fmu_is_reported_and_the_rows_before_are_on_disk() {
    let sandbox = Sandbox::new();
    let fmu = faulty_fmu(&sandbox, "aborts.fmu", "do_step_abort_at = 0.35\n");
    let out = sandbox.work().join("out.csv");
    let output = sandbox.harness_leaving_only(
        &[
            os("simulate"),
            fmu.as_os_str(),
            os("--start-value"),
            os("Float64_fixed_parameter=0.25"),
            os("--output-file"),
            out.as_os_str(),
        ],
        &["work/out.csv"],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(harness::crash::FMU_CRASHED),
        "exit status; stderr: {stderr}"
    );
    assert!(output.status.signal().is_none(), "not killed by the signal");
    let report = stderr
        .lines()
        .find(|l| l.starts_with("harness: ") && l.contains("crashed"))
        .unwrap_or_else(|| panic!("no report on stderr: {stderr}"));
    assert_eq!(
        report,
        format!(
            "harness: {}: instance \"Feedthrough\": the FMU crashed (abort, SIGABRT) in fmi2DoStep at t = 0.30000000000000004; the results written so far are kept",
            fmu.display()
        )
    );
    // The FMU's own last words came first, through the logger.
    assert!(
        stderr.contains("aborting the process on purpose at t = 0.30000000000000004"),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut expected = vec![HEADER.to_owned()];
    expected.extend(rows_before_the_crash());
    assert_eq!(csv.lines().collect::<Vec<_>>(), expected);
    assert!(csv.ends_with('\n'), "whole rows only");
    assert_eq!(
        std::fs::read_dir(sandbox.tmp()).unwrap().count(),
        0,
        "the unpacked FMU is removed"
    );
}

/// With `--output-file` the rows are formatted on a second thread: a crash after tens of
/// thousands of rows (many batches, the writer's buffer handed on many times) still leaves
/// every recorded row on disk, once, in order, and nothing after them.
#[test]
fn a_crash_after_many_rows_leaves_every_row_written_on_the_second_thread() {
    let sandbox = Sandbox::new();
    let fmu = faulty_fmu(
        &sandbox,
        "segfaults_late.fmu",
        "do_step_segfault_at = 300.005\n",
    );
    let out = sandbox.work().join("out.csv");
    let output = sandbox.harness_leaving_only(
        &[
            os("simulate"),
            fmu.as_os_str(),
            os("--start-value"),
            os("Float64_fixed_parameter=0.25"),
            os("--stop-time"),
            os("400"),
            os("--output-interval"),
            os("0.01"),
            os("--output-file"),
            out.as_os_str(),
        ],
        &["work/out.csv"],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("crashed (segmentation fault, SIGSEGV) in fmi2DoStep at t = 300"),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.ends_with('\n'), "whole rows only");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], HEADER);
    // fmpy's grid n * 0.01; the step from n = 30000 (t = 300) crashed.
    assert_eq!(
        lines.len(),
        1 + 30_001,
        "the header and rows n = 0 to 30000"
    );
    for (n, line) in lines[1..].iter().enumerate() {
        let t = harness::simulate::python_repr(n as f64 * 0.01);
        assert_eq!(*line, format!("{t},0.0,0.0,0.25,0,False"), "row {n}");
    }
}

#[test]
fn a_segfaulting_fmu_is_reported_and_stdout_has_the_rows_before() {
    let sandbox = Sandbox::new();
    let fmu = faulty_fmu(&sandbox, "segfaults.fmu", "do_step_segfault_at = 0.35\n");
    let output = sandbox.harness_leaving_only(
        &[
            os("simulate"),
            fmu.as_os_str(),
            os("--start-value"),
            os("Float64_fixed_parameter=0.25"),
        ],
        &[],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "harness: {}: instance \"Feedthrough\": the FMU crashed (segmentation fault, SIGSEGV) in fmi2DoStep at t = 0.30000000000000004 (address 0x10)",
            fmu.display()
        )),
        "{stderr}"
    );
    let stdout = String::from_utf8(output.stdout).unwrap();
    let mut expected = vec![HEADER.to_owned()];
    expected.extend(rows_before_the_crash());
    assert_eq!(stdout.lines().collect::<Vec<_>>(), expected);
}

#[test]
fn a_crash_at_the_first_step_leaves_the_initial_row() {
    let sandbox = Sandbox::new();
    let fmu = faulty_fmu(&sandbox, "first_step.fmu", "do_step_abort_at = 0\n");
    let out = sandbox.work().join("first.csv");
    let output = sandbox.harness_leaving_only(
        &[
            os("simulate"),
            fmu.as_os_str(),
            os("--output-file"),
            out.as_os_str(),
        ],
        &["work/first.csv"],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("in fmi2DoStep at t = 0;"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        format!("{HEADER}\n0.0,0.0,0.0,0.0,0,False\n")
    );
}

/// Not a test on its own: the child of `a_crash_outside_an_fmu_call_is_not_blamed_on_an_fmu`.
#[test]
#[ignore = "run as a child process by another test"]
fn child_aborts_outside_any_fmu_call() {
    if std::env::var_os("HARNESS_CRASH_CHILD").is_none() {
        return;
    }
    harness::crash::install();
    assert!(harness::crash::installed());
    std::process::abort();
}

#[test]
fn a_crash_outside_an_fmu_call_is_not_blamed_on_an_fmu() {
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_aborts_outside_any_fmu_call",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("HARNESS_CRASH_CHILD", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.signal(),
        Some(6),
        "the default action of SIGABRT: status {:?}, stderr {stderr}",
        output.status
    );
    assert!(!stderr.contains("the FMU crashed"), "{stderr}");
}

/// Not a test on its own: the child of `a_crash_on_one_thread_names_that_threads_instance`.
/// A healthy instance steps on one thread while another thread's instance aborts.
#[test]
#[ignore = "run as a child process by another test"]
fn child_crashes_on_one_of_two_threads() {
    let (Some(healthy), Some(doomed)) = (
        std::env::var_os("HARNESS_HEALTHY_FMU"),
        std::env::var_os("HARNESS_DOOMED_FMU"),
    ) else {
        return;
    };
    harness::crash::install();
    let healthy = harness::fmu::Fmu::open(std::path::Path::new(&healthy)).unwrap();
    let doomed = harness::fmu::Fmu::open(std::path::Path::new(&doomed)).unwrap();
    let started = |fmu: &harness::fmu::Fmu, name: &str| {
        let mut i = fmu.instantiate(name, false).unwrap();
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    };
    let mut a = started(&healthy, "healthy");
    let mut b = started(&doomed, "doomed");
    std::thread::scope(|s| {
        s.spawn(move || {
            let mut x = [0.0];
            for n in 0..u64::MAX {
                a.do_step(n as f64 * 1e-3, 1e-3, true).unwrap();
                a.get_real(&[4], &mut x).unwrap();
            }
        });
        s.spawn(move || {
            for n in 0..1000 {
                // Let the healthy thread get going first.
                std::thread::sleep(std::time::Duration::from_millis(2));
                b.do_step(n as f64 * 0.1, 0.1, true).unwrap();
            }
        });
    });
}

#[test]
fn a_crash_on_one_thread_names_that_threads_instance() {
    let healthy = pack_variant("healthy.fmu", None, None);
    let doomed = pack_variant("doomed.fmu", None, Some("do_step_abort_at = 0.5\n"));
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_crashes_on_one_of_two_threads",
            "--nocapture",
        ])
        .env("HARNESS_HEALTHY_FMU", &healthy)
        .env("HARNESS_DOOMED_FMU", &doomed)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "harness: {}: instance \"doomed\": the FMU crashed (abort, SIGABRT) in fmi2DoStep at t = 0.5;",
            doomed.display()
        )),
        "{stderr}"
    );
    assert!(!stderr.contains("instance \"healthy\""), "{stderr}");
}
