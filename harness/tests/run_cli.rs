//! `harness run` as a user calls it: exit status, messages, output directory.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::process::Command;

use support::workspace;

fn harness() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.current_dir(workspace());
    c
}

#[test]
fn a_bad_scenario_fails_with_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(
        &path,
        "name = \"bad\"\nplant = \"particle\"\nduration = 1.0\n[particle]\norder = 2\n[vehicles]\ncount = 1\ninitial = [{ x = 0.0, y = 0.0, course = 0.0 }]\n[controller]\n[rates]\ncontrol_hz = 30\n",
    )
    .unwrap();
    let out = harness().arg("run").arg(&path).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:11"), "{err}");
    assert!(err.contains("rates.control_hz"), "{err}");
}

#[test]
fn a_particle_run_writes_its_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = harness()
        .args([
            "run",
            "models/scenarios/fig2_2_parallel_particle.toml",
            "--controller",
            "native",
            "--quiet",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "--quiet prints nothing");
    for f in [
        "timeseries.csv",
        "summary.json",
        "trajectories.svg",
        "order_parameter.svg",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
}
