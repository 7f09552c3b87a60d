//! SIGINT and SIGTERM sent to a real `harness run` / `harness sweep` child: the loop stops at
//! the next tick, what was computed is on disk, summary.json says when, the unpacked FMU
//! directory is gone from `$TMPDIR`, and the exit status is 130 / 143. A run into a
//! directory that holds an older run removes that run's files first (and only those).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use support::{controller_fmu, workspace};

/// A long particle run through the FMU backend (so an unpacked FMU sits in `$TMPDIR`).
fn long_scenario(dir: &Path, fmu: &Path) -> PathBuf {
    let path = dir.join("long.toml");
    std::fs::write(
        &path,
        format!(
            r#"
name = "long"
plant = "particle"
duration = 5000.0
[particle]
order = 1
[vehicles]
count = 3
[vehicles.random]
x = [-5.0, 5.0]
y = [-5.0, 5.0]
[controller]
backend = "fmu"
fmu = "{}"
[rates]
physics_hz = 200
autopilot_hz = 50
control_hz = 20
mocap_hz = 20
log_hz = 20
"#,
            fmu.display()
        ),
    )
    .unwrap();
    path
}

fn spawn(args: &[&std::ffi::OsStr], tmp: &Path, work: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(work)
        .env("TMPDIR", tmp)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until `path` holds more than `bytes` bytes (the child is under way).
fn wait_for(path: &Path, bytes: u64, child: &mut Child) {
    let started = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) <= bytes {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the child ended early: {status}");
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "{} did not grow",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn send(child: &Child, signal: i32) {
    // SAFETY: kill with a live child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn sigint_stops_a_run_at_the_next_tick_and_cleans_up() {
    let root = tempfile::tempdir().unwrap();
    let (tmp, work) = (root.path().join("tmp"), root.path().join("work"));
    std::fs::create_dir_all(&tmp).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    let scenario = long_scenario(&work, &controller_fmu());
    let out = work.join("out");
    let mut child = spawn(
        &[
            "run".as_ref(),
            scenario.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "-q".as_ref(),
        ],
        &tmp,
        &work,
    );
    wait_for(&out.join("timeseries.csv"), 20_000, &mut child);
    assert!(
        entries(&tmp).iter().any(|n| n.starts_with("harness-fmu-")),
        "the FMU is unpacked while it runs: {:?}",
        entries(&tmp)
    );
    send(&child, libc::SIGINT);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t = "), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        entries(&tmp),
        Vec::<String>::new(),
        "the unpacked FMU is removed"
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let message = summary["error"]["message"].as_str().unwrap();
    let t = summary["error"]["time_s"].as_f64().unwrap();
    assert_eq!(message, format!("interrupted at t = {t} s (SIGINT)"));
    assert!(t > 0.0 && t < 5000.0, "{t}");
    assert_eq!(summary["simulated_s"].as_f64().unwrap(), t);
    // Every sample logged before t is on disk, complete; none after it.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header_len = csv.lines().next().unwrap().split(',').count();
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| {
            assert_eq!(l.split(',').count(), header_len, "a whole row: {l}");
            l.split(',').next().unwrap().parse().unwrap()
        })
        .collect();
    let last = *times.last().unwrap();
    assert!(
        last <= t && t - last <= 0.05 + 1e-9,
        "last row {last}, stop {t}"
    );
    assert_eq!(times.len() % 3, 0, "all three vehicles of each sample");
    assert!(out.join("trajectories.svg").exists());
}

#[test]
fn sigterm_stops_a_sweep_keeping_the_rows_done() {
    let root = tempfile::tempdir().unwrap();
    let (tmp, work) = (root.path().join("tmp"), root.path().join("work"));
    std::fs::create_dir_all(&tmp).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    let scenario = long_scenario(&work, &controller_fmu());
    let csv = work.join("sweep.csv");
    let mut child = spawn(
        &[
            "sweep".as_ref(),
            scenario.as_os_str(),
            "--seeds".as_ref(),
            "1..50".as_ref(),
            "--set".as_ref(),
            "duration=2.0".as_ref(),
            "--jobs".as_ref(),
            "1".as_ref(),
            "--out".as_ref(),
            csv.as_os_str(),
            "-q".as_ref(),
        ],
        &tmp,
        &work,
    );
    // The header and a few rows are out: the sweep is under way.
    let started = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 3 {
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended early");
        assert!(started.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(10));
    }
    send(&child, libc::SIGTERM);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("interrupted by SIGTERM"), "{stderr}");
    assert_eq!(entries(&tmp), Vec::<String>::new());
    let mut reader = csv::Reader::from_path(&csv).unwrap();
    let error = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "error")
        .unwrap();
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let rows = records.len();
    assert!((2..49).contains(&rows), "{rows} rows of 49");
    // Rows are whole and in run order; only the last may carry the interrupt.
    for (i, record) in records.iter().enumerate() {
        assert_eq!(&record[0], i.to_string(), "{record:?}");
        if i + 1 < rows {
            assert_eq!(&record[error], "", "{record:?}");
        } else if !record[error].is_empty() {
            assert!(record[error].contains("interrupted at t = "), "{record:?}");
        }
    }
}

#[test]
fn a_new_run_removes_the_files_of_the_previous_run_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let vehicle = workspace().join("models/albacore.toml");
    let submarine = dir.path().join("sub.toml");
    std::fs::write(
        &submarine,
        format!(
            "name = \"sub\"\nplant = \"submarine\"\nduration = 1.0\n[submarine]\nvehicle = \"{}\"\n\
             [vehicles]\ncount = 2\ninitial = [{{ x = 0.0, y = 0.0, course = 0.0 }}, {{ x = 0.0, y = 3.0, course = 0.0 }}]\n\
             [controller]\nbackend = \"native\"\n",
            vehicle.display()
        ),
    )
    .unwrap();
    let particle = dir.path().join("particle.toml");
    std::fs::write(
        &particle,
        "name = \"p\"\nplant = \"particle\"\nduration = 1.0\n[particle]\norder = 1\n\
         [vehicles]\ncount = 2\ninitial = [{ x = 0.0, y = 0.0, course = 0.0 }, { x = 0.0, y = 3.0, course = 0.0 }]\n\
         [controller]\nbackend = \"native\"\n",
    )
    .unwrap();
    let run = |scenario: &Path| {
        let output = Command::new(env!("CARGO_BIN_EXE_harness"))
            .arg("run")
            .arg(scenario)
            .arg("--out")
            .arg(&out)
            .arg("-q")
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    };
    run(&submarine);
    assert!(out.join("depth.svg").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    run(&particle);
    let names = entries(&out);
    assert!(
        !names.contains(&"depth.svg".to_owned()),
        "the submarine run's depth plot is gone: {names:?}"
    );
    assert!(names.contains(&"notes.txt".to_owned()), "{names:?}");
    assert!(names.contains(&"trajectories.svg".to_owned()), "{names:?}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"plant\": \"particle\""));
}
