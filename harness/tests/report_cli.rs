//! `harness report` on a scenario directory made by the test: two short particle scenarios
//! with `[thesis]` tables, one whose run fails, one that cannot be read, and a small sweep
//! definition. The page names every scenario, quotes its claim, links its plots, shows the
//! errors; the command exits non-zero.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::process::Command;

use support::workspace;

/// The shipped figure 2.2 scenario, shortened to `duration` s and renamed, with its
/// `[thesis]` claim replaced by `claim`.
fn particle(name: &str, duration: &str, claim: &str) -> String {
    let text =
        std::fs::read_to_string(workspace().join("models/scenarios/fig2_2_parallel_particle.toml"))
            .unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let line = if line.starts_with("name = ") {
            format!("name = \"{name}\"")
        } else if line.starts_with("duration = ") {
            format!("duration = {duration}")
        } else if line.starts_with("claim = ") {
            format!("claim = \"{claim}\"")
        } else {
            line.to_owned()
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

#[test]
fn the_page_has_every_scenario_its_claim_plots_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = dir.path().join("scenarios");
    let sweeps = dir.path().join("sweeps");
    let out = dir.path().join("report");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::create_dir_all(&sweeps).unwrap();
    std::fs::write(
        scenarios.join("a_good.toml"),
        particle("good_run", "10.0", "Headings align <quickly> & stay"),
    )
    .unwrap();
    // Fails mid-run: the FMU backend with an FMU that is not there.
    let failing = particle("failing_run", "2.0", "never seen").replace(
        "backend = \"native\"",
        "backend = \"fmu\"\nfmu = \"no/such.fmu\"",
    );
    std::fs::write(scenarios.join("b_failing.toml"), failing).unwrap();
    std::fs::write(
        scenarios.join("c_broken.toml"),
        "name = \"broken\"\nplant = 3\n",
    )
    .unwrap();
    std::fs::write(scenarios.join("ignored.txt"), "not a scenario").unwrap();
    std::fs::write(
        sweeps.join("gains.toml"),
        "name = \"gains\"\ntitle = \"Gain comparison\"\ndescription = \"K against K\"\n\
         scenario = \"models/scenarios/fig2_2_parallel_particle.toml\"\nseeds = \"1..3\"\n\
         compare = \"K\"\n[labels]\n\"-1.0\" = \"strong <K>\"\n\
         [[axis]]\nduration = [8.0]\n[[axis]]\nK = [-1.0, -0.2]\n",
    )
    .unwrap();

    let status = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args(["report", "--quiet", "--jobs", "2", "--out"])
        .arg(&out)
        .arg("--scenario-dir")
        .arg(&scenarios)
        .arg("--sweep-dir")
        .arg(&sweeps)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&status.stderr);
    assert!(
        !status.status.success(),
        "a failed scenario fails the command"
    );
    assert!(
        stderr.contains("failing_run") && stderr.contains("c_broken"),
        "{stderr}"
    );

    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>") && page.trim_end().ends_with("</html>"));
    assert!(!page.contains("<script"));
    // Every scenario, the good one's claim escaped, and its verdict: 10 s of the full-state
    // parallel law settles (2.75 s for seed 1 in the shipped 60 s run).
    for name in ["good_run", "failing_run", "c_broken"] {
        assert!(page.contains(&format!("<section id=\"{name}\">")), "{name}");
    }
    assert!(page.contains("Headings align &lt;quickly&gt; &amp; stay"));
    assert!(!page.contains("<quickly>"));
    assert!(page.contains("Figure 2.2 — good_run"));
    assert!(page.contains("<span class=\"holds\">holds</span>"));
    // The plots are linked and on disk, as `harness run` writes them.
    for plot in ["trajectories.svg", "order_parameter.svg"] {
        assert!(
            page.contains(&format!("<img src=\"good_run/{plot}\"")),
            "{plot}"
        );
        assert!(out.join("good_run").join(plot).is_file(), "{plot}");
    }
    assert!(out.join("good_run/summary.json").is_file());
    // Its replay is linked too; the failing run wrote none.
    assert!(page.contains("<a href=\"good_run/replay.html\">Replay the run</a>"));
    assert!(out.join("good_run/replay.html").is_file());
    assert!(!page.contains("failing_run/replay.html"));
    assert!(out.join("good_run/timeseries.csv").is_file());
    // The errors, named.
    let failing = &page[page.find("<section id=\"failing_run\">").unwrap()..];
    let failing = &failing[..failing.find("</section>").unwrap()];
    assert!(
        failing.contains("This scenario failed") && failing.contains("no/such.fmu"),
        "{failing}"
    );
    let broken = &page[page.find("<section id=\"c_broken\">").unwrap()..];
    assert!(
        broken.contains("c_broken.toml") && broken.contains("plant"),
        "{broken}"
    );
    assert!(!page.contains("ignored"));

    // The sweep section: 2 gains x 2 seeds, labels escaped, CSV linked and complete.
    assert!(page.contains("<h2>Gain comparison</h2>"));
    assert!(page.contains("strong &lt;K&gt;"));
    assert!(page.contains("href=\"sweeps/gains.csv\""));
    let csv = std::fs::read_to_string(out.join("sweeps/gains.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4, "{csv}");
    // Both gains converge within 8 s for seeds 1 and 2 (K = -1: 2.75 s and 3.3 s).
    assert!(page.contains("2 of 2"), "{page}");
}

#[test]
fn no_matching_scenario_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args([
            "report",
            "--quiet",
            "--scenarios",
            "nothing_like_this*",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("no scenario in models/scenarios matches `nothing_like_this*`"),
        "{e}"
    );
}
