//! Every broken FMU through the command line, in a sandbox (a fresh working directory and
//! `$TMPDIR`, the FMUs in a folder of their own): `harness simulate` and `harness info` fail
//! with exit status 1 and a message naming the file and the problem, and leave nothing
//! behind but the output file (zip-slip entries included: they would land in the sandbox).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;
mod robust_support;

use std::ffi::OsStr;

use robust_support::{fixtures, Sandbox};

#[test]
fn every_broken_fmu_fails_cleanly_through_the_cli() {
    let sandbox = Sandbox::new();
    let cases = fixtures::all(&sandbox.root().join("fmus"));
    assert!(cases.len() >= 26, "{} cases", cases.len());
    let out = sandbox.work().join("out.csv");
    for case in &cases {
        let path = case.path.display().to_string();
        let allowed: &[&str] = if case.partial_result {
            &["work/out.csv"]
        } else {
            &[]
        };
        let output = sandbox.harness_leaving_only(
            &[
                OsStr::new("simulate"),
                case.path.as_os_str(),
                OsStr::new("--output-file"),
                out.as_os_str(),
            ],
            allowed,
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(1),
            "{}: simulate: {stderr}",
            case.name
        );
        let report = stderr
            .lines()
            .find(|l| l.starts_with("harness: "))
            .unwrap_or_else(|| panic!("{}: no report: {stderr}", case.name));
        assert!(
            report.starts_with(&format!("harness: {path}: ")),
            "{}: does not start with the file: {report}",
            case.name
        );
        assert!(
            stderr.contains(&case.problem),
            "{}: expected {:?} in {stderr}",
            case.name,
            case.problem
        );
        assert!(!stderr.contains("panicked"), "{}: {stderr}", case.name);
        if case.partial_result {
            // 0, 0.1, 0.2 and 0.3 were computed before the step from 0.3 failed.
            let csv = std::fs::read_to_string(&out).unwrap();
            let times: Vec<&str> = csv
                .lines()
                .skip(1)
                .map(|l| l.split(',').next().unwrap())
                .collect();
            assert_eq!(times, ["0.0", "0.1", "0.2", "0.30000000000000004"]);
            std::fs::remove_file(&out).unwrap();
        }

        let output =
            sandbox.harness_leaving_only(&[OsStr::new("info"), case.path.as_os_str()], &[]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        if case.info_fails {
            assert_eq!(
                output.status.code(),
                Some(1),
                "{}: info: {stderr}",
                case.name
            );
            assert!(
                stderr.starts_with(&format!("harness: {path}: ")) && stderr.contains(&case.problem),
                "{}: info: {stderr}",
                case.name
            );
        } else {
            assert!(output.status.success(), "{}: info: {stderr}", case.name);
        }
    }
}

#[test]
fn a_directory_given_as_the_fmu_fails_cleanly() {
    let sandbox = Sandbox::new();
    let dir = sandbox.root().join("fmus");
    for command in ["simulate", "info"] {
        let output = sandbox.harness_leaving_only(&[OsStr::new(command), dir.as_os_str()], &[]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert_eq!(
            stderr.trim_end(),
            format!(
                "harness: {}: it is a directory; give the .fmu file (a zip archive)",
                dir.display()
            )
        );
    }
}
