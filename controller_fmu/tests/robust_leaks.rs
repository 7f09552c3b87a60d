//! The short form of the leak check (scripts/leakcheck.sh runs the long one): the
//! robust_cycles binary under valgrind memcheck, which must report no byte definitely lost;
//! and the same binary leaking one allocation on purpose, which valgrind must catch (so the
//! check can fail). Skipped, with a message, where valgrind is not installed, except under
//! CI=true, where a missing valgrind fails (scripts/test.sh installs it).
//!
//! `FMU_LEAKCHECK_CYCLES` sets N (default 300: about 5 s of valgrind here).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
use std::process::Command;

const BINARY: &str = env!("CARGO_BIN_EXE_robust_cycles");

/// Whether valgrind is there; under CI=true its absence is a failure, not a skip.
fn valgrind_present() -> bool {
    let present = valgrind_runs();
    assert!(
        present || std::env::var("CI").as_deref() != Ok("true"),
        "valgrind is not installed; under CI=true the leak check may not skip (scripts/test.sh installs it)"
    );
    present
}

fn valgrind_runs() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// (valgrind's exit code, definitely lost bytes, the binary's summary line)
fn memcheck(args: &[&str]) -> (i32, u64, String) {
    let output = Command::new("valgrind")
        .args([
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--error-exitcode=1",
        ])
        .arg(BINARY)
        .args(args)
        .output()
        .expect("run valgrind");
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout).trim().to_string();
    let lost = if stderr.contains("All heap blocks were freed") {
        0
    } else {
        let line = stderr
            .lines()
            .find(|l| l.contains("definitely lost:"))
            .unwrap_or_else(|| panic!("no leak summary from valgrind:\n{stderr}"));
        let bytes = line.split("definitely lost:").nth(1).unwrap();
        let bytes = bytes.split("bytes").next().unwrap().trim().replace(',', "");
        bytes
            .parse()
            .unwrap_or_else(|_| panic!("cannot read {line}"))
    };
    let code = output.status.code().expect("valgrind killed by a signal");
    (code, lost, stdout)
}

#[test]
fn no_byte_definitely_lost_over_many_life_cycles() {
    if !valgrind_present() {
        println!("SKIPPED: valgrind is not installed; the leak check did not run");
        return;
    }
    let cycles = std::env::var("FMU_LEAKCHECK_CYCLES").unwrap_or_else(|_| "300".into());
    let (code, lost, summary) = memcheck(&["--cycles", &cycles]);
    println!("{summary}");
    println!("valgrind: {lost} bytes definitely lost after {cycles} + {cycles} cycles");
    assert_eq!(lost, 0, "definitely lost bytes");
    assert_eq!(code, 0, "valgrind or robust_cycles failed: {summary}");
    assert!(
        summary.contains(&format!("{cycles} instance life cycles")),
        "{summary}"
    );
}

#[test]
fn a_deliberate_leak_is_caught() {
    if !valgrind_present() {
        println!("SKIPPED: valgrind is not installed; the leak check did not run");
        return;
    }
    let (code, lost, _) = memcheck(&["--cycles", "2", "--leak-one"]);
    assert_eq!(lost, 1000, "the 1000-byte leak");
    assert_eq!(code, 1, "valgrind's --error-exitcode");
}
