//! fmi2DoStep returning anything but fmi2OK is explained in the log, and no FMU of this
//! project returns fmi2Discard without reporting fmi2Terminated (fmpy retries a
//! discarded step forever); the controller FMU never returns it at all.
//!
//! Every way fmi2DoStep can fail is provoked here, and each must give fmi2Error with a line
//! "fmi2DoStep: ..." that says why. The sources of the FMUs are searched for fmi2Discard; the
//! fuzzer (robust_fuzz.rs) checks at run time that no call of any kind ever returns it.
mod robust_support;

use controller_fmu::fmi2;
use fmi::*;
use robust_support::{vr, Host};
use std::path::{Path, PathBuf};

const H: f64 = 0.05;

fn initialized(start: f64) -> Host {
    let mut host = Host::new("stepper", false);
    // SAFETY: a live instance.
    unsafe {
        fmi2::fmi2SetupExperiment(host.c, fmi2False, 0.0, start, fmi2False, 0.0);
        fmi2::fmi2EnterInitializationMode(host.c);
        assert_eq!(
            fmi2::fmi2ExitInitializationMode(host.c),
            fmi2Status::OK,
            "{:?}",
            host.log()
        );
    }
    host.log();
    host
}

fn do_step(host: &Host, t: f64, h: f64) -> fmi2Status {
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2DoStep(host.c, t, h, fmi2True) }
}

/// The step failed with fmi2Error and one error line of fmi2DoStep containing all of `parts`.
fn explained(host: &mut Host, status: fmi2Status, parts: &[&str]) {
    let log = host.log();
    assert_eq!(status, fmi2Status::Error, "{log:?}");
    assert!(
        log.iter().any(|l| l.status == fmi2Status::Error.0
            && l.message.starts_with("fmi2DoStep: ")
            && parts.iter().all(|p| l.message.contains(p))),
        "no fmi2DoStep line with {parts:?}: {log:?}"
    );
}

#[test]
fn every_failed_step_is_explained() {
    // Not yet initialised, or in initialization mode.
    let mut host = Host::new("early", false);
    let s = do_step(&host, 0.0, H);
    explained(&mut host, s, &["illegal call sequence", "instantiated"]);
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2EnterInitializationMode(host.c) };
    let s = do_step(&host, 0.0, H);
    explained(
        &mut host,
        s,
        &["illegal call sequence", "initializationMode"],
    );

    // Bad step sizes and communication points; each refusal leaves the instance usable.
    let mut host = initialized(1.0);
    for h in [0.0, -0.0, -H, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = do_step(&host, 1.0, h);
        explained(
            &mut host,
            s,
            &["communicationStepSize", "must be positive and finite"],
        );
    }
    for t in [f64::NAN, f64::INFINITY, 0.0, 1.0 + 1e-6, 1.0 + H] {
        let s = do_step(&host, t, H);
        explained(
            &mut host,
            s,
            &[
                "currentCommunicationPoint",
                "previous communication point is 1",
            ],
        );
    }
    let s = do_step(&host, 1.0, f64::MAX);
    assert_eq!(
        s,
        fmi2Status::OK,
        "a huge but finite step: {:?}",
        host.log()
    );
    let s = do_step(&host, f64::MAX, f64::MAX);
    explained(
        &mut host,
        s,
        &["t + h = inf", "beyond the range of a double"],
    );

    // After fmi2Terminate.
    let mut host = initialized(0.0);
    assert_eq!(do_step(&host, 0.0, H), fmi2Status::OK);
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2Terminate(host.c) };
    let s = do_step(&host, H, H);
    explained(&mut host, s, &["illegal call sequence", "terminated"]);

    // A diverging controller (forward Euler at K2 = 1e4), then the error state.
    let mut host = Host::new("diverging", false);
    // SAFETY: a live instance; arrays of one element.
    unsafe {
        fmi2::fmi2SetInteger(host.c, &vr("observer_integrator"), 1, &1);
        fmi2::fmi2SetReal(host.c, &vr("K2"), 1, &1e4);
        fmi2::fmi2EnterInitializationMode(host.c);
        fmi2::fmi2ExitInitializationMode(host.c);
        fmi2::fmi2SetBoolean(host.c, &vr("nbr[1].valid"), 1, &1);
    }
    let mut n = 0;
    let status = loop {
        // SAFETY: as above.
        unsafe { fmi2::fmi2SetReal(host.c, &vr("nbr[1].x"), 1, &(n as f64).sin()) };
        let s = do_step(&host, n as f64 * H, H);
        if s != fmi2Status::OK {
            break s;
        }
        n += 1;
        assert!(n < 10_000, "never diverged");
    };
    explained(&mut host, status, &["output", "diverged", "error state"]);
    let s = do_step(&host, n as f64 * H, H);
    explained(&mut host, s, &["illegal call sequence", "state error"]);
}

#[test]
fn a_good_step_logs_no_warning_or_error() {
    let mut host = initialized(0.0);
    for n in 0..100 {
        assert_eq!(do_step(&host, n as f64 * H, H), fmi2Status::OK);
    }
    assert!(host.log().is_empty());
    let mut terminated = -1;
    // SAFETY: a live instance, a pointer to a local.
    let s =
        unsafe { fmi2::fmi2GetBooleanStatus(host.c, fmi2StatusKind::Terminated, &mut terminated) };
    assert_eq!((s, terminated), (fmi2Status::OK, fmi2False));
}

/// Lines of Rust source that are code, not comments.
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split("//").next().unwrap_or("")))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Lines (1-based number, code) of the non-comment code of `file` containing "Discard".
fn discard_lines(text: &str) -> Vec<(usize, String)> {
    code_lines(text)
        .filter(|(_, code)| code.contains("Discard") || code.contains("fmi2Status(2)"))
        .map(|(n, code)| (n, code.trim().to_string()))
        .collect()
}

/// fmpy retries a step that returned fmi2Discard until fmi2GetBooleanStatus(fmi2Terminated)
/// says true. The rule, checked on the sources: the controller FMU never returns fmi2Discard
/// (the fuzzer checks that at run time too); a test FMU (test_fmus/*) may, but only right
/// after setting its `terminated` flag (within the 3 lines before), and its
/// fmi2GetBooleanStatus must report that flag.
#[test]
fn no_fmi2_discard_without_fmi2_terminated() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut files = Vec::new();
    rust_files(&root.join("controller_fmu/src"), &mut files);
    assert!(files.len() > 10, "found only {files:?}");
    let mut offending = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for (n, code) in discard_lines(&text) {
            offending.push(format!("{}:{n}: {code}", file.display()));
        }
    }
    assert!(
        offending.is_empty(),
        "fmi2Discard in the controller FMU (fmpy would retry the step forever):\n{}",
        offending.join("\n")
    );

    let Ok(test_fmus) = std::fs::read_dir(root.join("test_fmus")) else {
        return;
    };
    for fmu in test_fmus
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
    {
        let mut files = Vec::new();
        rust_files(&fmu, &mut files);
        let mut discards = 0;
        let mut reports_terminated = false;
        for file in &files {
            let text = std::fs::read_to_string(file).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            for (n, code) in discard_lines(&text) {
                discards += 1;
                // Set just before, or (on the export frame) `terminate: true` in the
                // Failure::Discard just after.
                let near = &lines[n.saturating_sub(4)..(n + 4).min(lines.len())];
                assert!(
                    near.iter()
                        .any(|l| l.contains("terminated = true") || l.contains("terminate: true")),
                    "{}:{n}: `{code}` without setting `terminated = true` just before",
                    file.display()
                );
            }
            if let Some(at) = text.find("fn fmi2GetBooleanStatus") {
                let body: String = text[at..].lines().take(25).collect();
                reports_terminated = body.contains(".terminated");
            }
        }
        // On the export frame, fmi2GetBooleanStatus answers from the instance's flag.
        let frame =
            std::fs::read_to_string(root.join("fmi_export/src/instance.rs")).unwrap_or_default();
        if let Some(at) = frame.find("fn boolean_status") {
            let body: String = frame[at..].lines().take(12).collect();
            reports_terminated |= body.contains(".terminated");
        }
        if discards > 0 {
            assert!(
                reports_terminated,
                "{}: returns fmi2Discard but its fmi2GetBooleanStatus does not report the \
                 terminated flag",
                fmu.display()
            );
        }
    }
}
