//! `harness bench --quick` runs and prints every section, and `--markdown` writes them with
//! the machine. No timing is asserted: the figures of a smoke run mean nothing.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use std::path::{Path, PathBuf};
use std::process::Command;

fn cargo() -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.arg("run")
        .arg("--release")
        .arg("--quiet")
        .arg("--manifest-path")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml"));
    c
}

/// Pack `package`'s FMU with its pack binary into `out`.
fn pack(package: &str, binary: &str, out: &Path) {
    let output = cargo()
        .args(["-p", package, "--bin", binary, "--", "--out"])
        .arg(out)
        .output()
        .expect("running cargo");
    assert!(
        output.status.success(),
        "{binary} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn quick_bench_prints_every_section_and_writes_markdown() {
    let dir = tempfile::tempdir().unwrap();
    let controller: PathBuf = dir.path().join("FormationController.fmu");
    let feedthrough: PathBuf = dir.path().join("Feedthrough.fmu");
    pack("controller_fmu", "pack", &controller);
    pack("feedthrough_fmu", "pack_feedthrough", &feedthrough);
    let markdown = dir.path().join("BENCHMARKS.md");
    std::fs::write(
        &markdown,
        "# Ours\n<!-- harness bench: figures begin -->\nold\n<!-- harness bench: figures end -->\n## Kept\n",
    )
    .unwrap();
    // From the project root, where the scenario and the vehicle file it names are.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(&root)
        .args(["bench", "--quick", "--fmu"])
        .arg(&controller)
        .arg("--feedthrough")
        .arg(&feedthrough)
        .arg("--markdown")
        .arg(&markdown)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "stdout:\n{stdout}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let titles = [
        "== Closed loop: five submarines",
        "== Scaling: wall time per simulated second",
        "== Scaling, particle plant: wall time per simulated second",
        "== Plant: cost per vehicle per physics step",
        "== FMU: one fmi2DoStep of the controller",
        "== Master against fmpy",
    ];
    for title in titles {
        assert!(stdout.contains(title), "{title:?} missing from:\n{stdout}");
    }
    // Every row of every table is there: rows start with these words, per section.
    let section = |title: &str| -> Vec<&str> {
        let start = stdout.find(title).expect("the title was found");
        let rest = &stdout[start + title.len()..];
        let end = rest.find("\n== ").unwrap_or(rest.len());
        rest[..end].lines().collect()
    };
    let rows = |title: &str, first: &[&str]| {
        section(title)
            .iter()
            .filter(|l| first.contains(&l.split_whitespace().next().unwrap_or("")))
            .count()
    };
    assert_eq!(rows(titles[0], &["FMU", "native"]), 2, "{stdout}");
    assert_eq!(rows(titles[1], &["2", "4"]), 2, "{stdout}");
    assert!(stdout.contains("fitted growth"), "{stdout}");
    assert_eq!(rows(titles[2], &["5", "16"]), 2, "{stdout}");
    assert!(section(titles[2])
        .iter()
        .any(|l| l.contains("fitted growth")));
    assert_eq!(rows(titles[3], &["rapier"]), 10, "{stdout}");
    let floor_rows = section(titles[3])
        .iter()
        .filter(|l| l.starts_with("RK4 floor, same force model"))
        .count();
    assert_eq!(floor_rows, 4, "{stdout}");
    assert_eq!(rows(titles[4], &["4", "15"]), 6, "{stdout}");
    assert_eq!(rows(titles[4], &["63"]), 3, "{stdout}");
    // fmpy either ran (both FMUs, CSVs identical byte for byte) or the section says why not;
    // under CI=true it must have run (scripts/test.sh makes the venv before cargo test).
    let fmpy_ran = stdout.matches("identical CSV").count() == 2;
    if std::env::var("CI").as_deref() == Ok("true") {
        assert!(
            fmpy_ran,
            "under CI=true the fmpy comparison may not skip:\n{stdout}"
        );
    }
    assert!(fmpy_ran || stdout.contains("SKIPPED"), "{stdout}");

    let md = std::fs::read_to_string(&markdown).unwrap();
    assert!(
        md.starts_with("# Ours\n<!-- harness bench: figures begin -->\nMeasured "),
        "{md}"
    );
    assert!(
        md.ends_with("<!-- harness bench: figures end -->\n## Kept\n"),
        "{md}"
    );
    assert!(!md.contains("\nold\n"));
    assert!(md.contains("logical CPUs") && md.contains("rustc"), "{md}");
    for title in titles {
        assert!(
            md.contains(&title.replace("== ", "### ")),
            "{title:?} missing from:\n{md}"
        );
    }
}

#[test]
fn bad_arguments_are_refused_with_a_message() {
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_harness"))
            .arg("bench")
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(run(&["--quick", "--repeat", "0"]).contains("--repeat must be at least 1"));
    let missing = run(&["--quick", "--section", "fmu", "--fmu", "/nonexistent/X.fmu"]);
    assert!(
        missing.contains("/nonexistent/X.fmu: no such FMU"),
        "{missing}"
    );
    assert!(run(&["--section", "nonsense"]).contains("nonsense"));
}
