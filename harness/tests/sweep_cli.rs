//! `harness sweep` as a user calls it: rows, order, determinism across --jobs, shards that
//! concatenate into the single-run table, --set errors, failing runs, definition files; and
//! a row's metrics against `harness run` on the same scenario written out by hand.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::process::{Command, Output};

use support::workspace;

const SCENARIO: &str = "models/scenarios/fig2_2_parallel_particle.toml";

fn harness(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args(args)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn err(out: &Output) -> String {
    assert!(!out.status.success(), "expected a failure");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A short sweep: 2 gains x 3 seeds of 8 s particle runs.
fn sweep(extra: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        SCENARIO,
        "--seeds",
        "1..4",
        "--set",
        "K=-1,-0.5",
        "--set",
        "duration=8",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    harness(&args)
}

fn field<'a>(header: &'a str, row: &'a str, name: &str) -> &'a str {
    let i = header.split(',').position(|h| h == name).unwrap();
    row.split(',').nth(i).unwrap()
}

#[test]
fn one_row_per_run_in_run_order() {
    let csv = ok(&sweep(&["--jobs", "2"]));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "{csv}");
    assert!(lines[0].starts_with("run,seed,K,duration,order_parameter_final,time_to_order_0_99_s,"));
    assert!(lines[0].ends_with(
        ",order_min_last_half,order_max_last_half,velocity_error_mean_last_half,position_error_mean_last_half,error"
    ));
    let expected = [
        ("0", "1", "-1"),
        ("1", "2", "-1"),
        ("2", "3", "-1"),
        ("3", "1", "-0.5"),
        ("4", "2", "-0.5"),
        ("5", "3", "-0.5"),
    ];
    for (line, (run, seed, k)) in lines[1..].iter().zip(expected) {
        assert_eq!(field(lines[0], line, "run"), run);
        assert_eq!(field(lines[0], line, "seed"), seed);
        assert_eq!(field(lines[0], line, "K"), k);
        assert_eq!(field(lines[0], line, "duration"), "8");
        assert_eq!(field(lines[0], line, "error"), "");
        // Parallel formation: order parameter in (0, 1], no circle metrics.
        let p: f64 = field(lines[0], line, "order_parameter_final")
            .parse()
            .unwrap();
        assert!(p > 0.0 && p <= 1.0 + 1e-12, "{p}");
        assert_eq!(field(lines[0], line, "center_spread_final_m"), "");
        let lo: f64 = field(lines[0], line, "order_min_last_half")
            .parse()
            .unwrap();
        let hi: f64 = field(lines[0], line, "order_max_last_half")
            .parse()
            .unwrap();
        assert!(lo <= p && p <= hi, "{lo} {p} {hi}");
    }
}

#[test]
fn jobs_do_not_change_a_byte() {
    let one = ok(&sweep(&["--jobs", "1"]));
    let two = ok(&sweep(&["--jobs", "2"]));
    let four = ok(&sweep(&["--jobs", "4"]));
    assert_eq!(one, two);
    assert_eq!(one, four);
}

#[test]
fn shards_concatenate_into_the_single_run_table() {
    let single = ok(&sweep(&["--jobs", "2"]));
    let dir = tempfile::tempdir().unwrap();
    let mut joined = Vec::new();
    for shard in ["1/4", "2/4", "3/4", "4/4"] {
        let file = dir.path().join(format!("shard{}.csv", &shard[..1]));
        let out = sweep(&[
            "--shard",
            shard,
            "--jobs",
            "1",
            "--out",
            file.to_str().unwrap(),
        ]);
        assert!(ok(&out).is_empty(), "--out writes nothing on stdout");
        joined.extend(std::fs::read(&file).unwrap());
    }
    assert_eq!(String::from_utf8(joined).unwrap(), single);
    // 6 runs in 4 blocks: [0, 1), [1, 3), [3, 4), [4, 6).
    let two = std::fs::read_to_string(dir.path().join("shard2.csv")).unwrap();
    let runs: Vec<&str> = two.lines().map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(runs, ["1", "2"]);
    assert!(ok(&sweep(&["--no-header"]))
        .lines()
        .next()
        .unwrap()
        .starts_with("0,1,-1,8,"));
}

#[test]
fn bad_settings_are_errors_naming_them() {
    for (set, expect) in [
        ("k2=1,2", "--set k2=1,2: unknown setting `k2`"),
        (
            "K=abc",
            "--set K=abc: key `controller.parameters.K`: invalid type: string",
        ),
        ("observer_kind=1,4", "--set observer_kind=4:"),
        (
            "box_size=-2",
            "--set box_size=-2: `box_size` must be a positive length",
        ),
        ("vehicles.random.xx=1", "unknown field `xx`"),
        (
            "mocap.position_noise_std=0.01",
            "[mocap] applies to plant = \"submarine\"",
        ),
        ("seed=1,2", "--seeds"),
        ("K", "expected NAME=V1,V2"),
    ] {
        let e = err(&harness(&[
            "sweep", SCENARIO, "--seeds", "1..2", "--set", set,
        ]));
        assert!(e.contains(expect), "{set}: {e}");
    }
    let e = err(&harness(&["sweep", SCENARIO, "--seeds", "3..1"]));
    assert!(e.contains("--seeds 3..1: the range is empty"), "{e}");
    let e = err(&harness(&[
        "sweep", SCENARIO, "--seeds", "1..2", "--shard", "3/2",
    ]));
    assert!(e.contains("--shard 3/2"), "{e}");
    let e = err(&harness(&[
        "sweep", SCENARIO, "--seeds", "1..2", "--set", "K=1", "--set", "K=2",
    ]));
    assert!(e.contains("`K` is set twice"), "{e}");
}

#[test]
fn a_failing_run_fills_its_error_column_and_the_rest_run() {
    // Each value is fine alone; 5 vehicles 0.9 m apart do not fit in a 1 m box.
    let out = harness(&[
        "sweep",
        SCENARIO,
        "--seeds",
        "1",
        "--set",
        "box_size=1,10",
        "--set",
        "vehicles.random.min_separation=0.9",
        "--set",
        "duration=2",
    ]);
    let e = err(&out);
    assert!(e.contains("1 of 2 run(s) failed"), "{e}");
    let csv = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(
        lines[1].ends_with("cannot place 5 vehicles 0.9 m apart in the box"),
        "{}",
        lines[1]
    );
    assert!(
        lines[2].ends_with(','),
        "the second run finished: {}",
        lines[2]
    );
}

/// The scenario file with `seed`, `K` and `duration` replaced by text edits (not through the
/// sweep's TOML rewriting).
fn edited(seed: u64, k: &str, duration: &str) -> String {
    let text = std::fs::read_to_string(workspace().join(SCENARIO)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let replaced = if line.starts_with("seed = ") {
            format!("seed = {seed}")
        } else if line.starts_with("K = ") {
            format!("K = {k}")
        } else if line.starts_with("duration = ") {
            format!("duration = {duration}")
        } else {
            line.to_owned()
        };
        out.push_str(&replaced);
        out.push('\n');
    }
    assert!(out.contains(&format!("K = {k}\n")) && out.contains(&format!("seed = {seed}\n")));
    out
}

#[test]
fn a_sweep_row_has_the_metrics_of_harness_run() {
    let csv = ok(&sweep(&["--jobs", "2"]));
    let lines: Vec<&str> = csv.lines().collect();
    let dir = tempfile::tempdir().unwrap();
    for (row, seed, k) in [(1, 2, "-1.0"), (5, 3, "-0.5")] {
        let file = dir.path().join(format!("s{row}.toml"));
        std::fs::write(&file, edited(seed, k, "8.0")).unwrap();
        let out_dir = dir.path().join(format!("out{row}"));
        ok(&harness(&[
            "run",
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            out_dir.to_str().unwrap(),
        ]));
        // Numbers compared as text parsed by Rust (serde_json's default float parser may be
        // off by an ulp).
        let text = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
        let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
        let metrics = summary["metrics"].as_object().unwrap();
        assert!(metrics.len() >= 10);
        for name in metrics.keys() {
            let key = format!("\"{name}\": ");
            let line = text
                .lines()
                .find(|l| l.trim_start().starts_with(&key))
                .unwrap();
            let json = line.trim().trim_start_matches(&key).trim_end_matches(',');
            let cell = field(lines[0], lines[row + 1], name);
            if json == "null" {
                assert_eq!(cell, "", "{name}");
            } else {
                assert_eq!(
                    cell.parse::<f64>().unwrap(),
                    json.parse::<f64>().unwrap(),
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn a_definition_sets_tied_values_together() {
    let dir = tempfile::tempdir().unwrap();
    let def = dir.path().join("def.toml");
    std::fs::write(
        &def,
        format!(
            "name = \"tied\"\nscenario = \"{SCENARIO}\"\nseeds = \"1..3\"\nfull_seeds = \"1..=3\"\n\
             [[axis]]\nK = [-1.0, -0.5]\nKp = [1.0, 2.0]\n[[axis]]\nduration = [3.0]\n"
        ),
    )
    .unwrap();
    let csv = ok(&harness(&[
        "sweep",
        "--definition",
        def.to_str().unwrap(),
        "--quiet",
    ]));
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("run,seed,K,Kp,duration,"),
        "{}",
        lines[0]
    );
    let cells: Vec<(&str, &str, &str)> = lines[1..]
        .iter()
        .map(|l| {
            (
                field(lines[0], l, "seed"),
                field(lines[0], l, "K"),
                field(lines[0], l, "Kp"),
            )
        })
        .collect();
    assert_eq!(
        cells,
        [
            ("1", "-1.0", "1.0"),
            ("2", "-1.0", "1.0"),
            ("1", "-0.5", "2.0"),
            ("2", "-0.5", "2.0")
        ]
    );
    let full = ok(&harness(&[
        "sweep",
        "--definition",
        def.to_str().unwrap(),
        "--full",
        "-q",
    ]));
    assert_eq!(full.lines().count(), 1 + 6);
    std::fs::write(
        &def,
        format!("name = \"tied\"\nscenario = \"{SCENARIO}\"\nseeds = \"1..3\"\n[[axis]]\nK = [-1.0, -0.5]\nKp = [1.0]\n"),
    )
    .unwrap();
    let e = err(&harness(&["sweep", "--definition", def.to_str().unwrap()]));
    assert!(
        e.contains("def.toml: axis[0]: `Kp` has 1 values but `K` has 2"),
        "{e}"
    );
}

/// The last-half figures recomputed from the logs that --keep-runs writes: |p_theta| from
/// the true courses (2.7) in timeseries.csv and the position-estimate error from the
/// estimate and true relative position columns of neighbours.csv (asked for with
/// `--set log.neighbours=true`).
#[test]
fn last_half_figures_match_the_kept_timeseries() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("runs");
    let csv = ok(&harness(&[
        "sweep",
        "models/scenarios/fig3_3_parallel_observer_particle.toml",
        "--seeds",
        "4",
        "--set",
        "duration=6",
        "--set",
        "log.neighbours=true",
        "--quiet",
        "--keep-runs",
        keep.to_str().unwrap(),
    ]));
    let lines: Vec<&str> = csv.lines().collect();
    let get = |name: &str| field(lines[0], lines[1], name).parse::<f64>().unwrap();

    let read = |file: &str| {
        let text = std::fs::read_to_string(keep.join("run_00000").join(file)).unwrap();
        let mut rows = text.lines();
        let header: Vec<String> = rows.next().unwrap().split(',').map(str::to_owned).collect();
        let cells: Vec<Vec<String>> = rows
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        (header, cells)
    };
    let (header, series) = read("timeseries.csv");
    let col = |header: &[String], name: &str| header.iter().position(|h| h == name).unwrap();
    let (time, course) = (col(&header, "time"), col(&header, "course"));
    let mut by_time: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    for cells in &series {
        let t: f64 = cells[time].parse().unwrap();
        if by_time.last().is_none_or(|(last, _, _)| *last != t) {
            by_time.push((t, Vec::new(), Vec::new()));
        }
        by_time
            .last_mut()
            .unwrap()
            .1
            .push(cells[course].parse().unwrap());
    }
    let (nh, neighbours) = read("neighbours.csv");
    let v = |cells: &[String], name: &str| cells[col(&nh, name)].parse::<f64>().unwrap();
    for cells in &neighbours {
        if cells[col(&nh, "est_x")].is_empty() {
            continue;
        }
        let t = v(cells, "time");
        let entry = by_time.iter_mut().find(|(u, _, _)| *u == t).unwrap();
        let (ex, ey) = (v(cells, "est_x"), v(cells, "est_y"));
        let (x, y) = (v(cells, "x"), v(cells, "y"));
        entry.2.push((ex - x).hypot(ey - y));
    }
    let end = by_time.last().unwrap().0;
    assert!((end - 6.0).abs() < 1e-12);
    let late: Vec<_> = by_time.iter().filter(|(t, _, _)| *t >= end / 2.0).collect();
    let order: Vec<f64> = late
        .iter()
        .map(|(_, c, _)| {
            let n = c.len() as f64;
            (c.iter().map(|a| a.cos()).sum::<f64>() / n)
                .hypot(c.iter().map(|a| a.sin()).sum::<f64>() / n)
        })
        .collect();
    let lo = order.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = order.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let errors: Vec<f64> = late
        .iter()
        .flat_map(|(_, _, e)| e.iter().copied())
        .collect();
    assert_eq!(
        errors.len(),
        late.len() * 5 * 4,
        "every pair at every late sample"
    );
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    for (name, expected) in [
        ("order_min_last_half", lo),
        ("order_max_last_half", hi),
        ("position_error_mean_last_half", mean),
    ] {
        let got = get(name);
        assert!(
            (got - expected).abs() <= 1e-12 * expected.abs().max(1e-3),
            "{name}: {got} vs {expected}"
        );
    }
    assert!(lo < hi && hi <= 1.0 + 1e-12);
}

/// Manual shards written with --out carry manifests; `harness sweep merge` checks them and
/// gives the single-run table. The Slurm job script, without a cluster: --slurm-dry-run.
#[test]
fn shard_parts_merge_and_the_slurm_script_runs_each_shard() {
    let single = ok(&sweep(&["--jobs", "2"]));
    let dir = tempfile::tempdir().unwrap();
    let parts: Vec<String> = (1..=3)
        .map(|i| {
            let file = dir.path().join(format!("p{i}.csv"));
            let file = file.to_str().unwrap().to_owned();
            ok(&sweep(&["--shard", &format!("{i}/3"), "--out", &file]));
            assert!(std::path::Path::new(&format!("{file}.manifest.json")).exists());
            file
        })
        .collect();
    let merged = dir.path().join("merged.csv");
    let merged = merged.to_str().unwrap();
    let mut args = vec!["sweep", "merge", &parts[2], &parts[0], &parts[1]];
    args.extend(["--out", merged]);
    ok(&harness(&args));
    assert_eq!(std::fs::read_to_string(merged).unwrap(), single);
    // A part of another sweep (other seeds) is refused, naming both files.
    let other = dir.path().join("other.csv");
    let other = other.to_str().unwrap();
    ok(&harness(&[
        "sweep",
        SCENARIO,
        "--seeds",
        "1..4",
        "--set",
        "K=-1,-0.5",
        "--set",
        "duration=9",
        "--quiet",
        "--shard",
        "2/3",
        "--out",
        other,
    ]));
    let e = err(&harness(&[
        "sweep", "merge", &parts[0], other, &parts[2], "--out", merged,
    ]));
    assert!(
        e.contains("belong to different sweeps") && e.contains("other.csv"),
        "{e}"
    );

    let out = sweep(&[
        "--slurm",
        "--shards",
        "3",
        "--out",
        merged,
        "--slurm-arg=--partition=short",
        "--slurm-arg=--time=10",
        "--slurm-dry-run",
    ]);
    let script = ok(&out);
    for line in [
        "#SBATCH --array=0-2\n",
        "#SBATCH --partition=short\n",
        "#SBATCH --time=10\n",
        "shard=$((SLURM_ARRAY_TASK_ID + 1))\n",
        "--jobs \"${SLURM_CPUS_PER_TASK:-1}\" --quiet --shard \"$shard/3\" --out \"$part\"\n",
    ] {
        assert!(script.contains(line), "{line} in\n{script}");
    }
    let scenario = workspace().join(SCENARIO);
    assert!(
        script.contains(&format!(
            " sweep {} --seeds 1..4 --set K=-1,-0.5 --set duration=8 ",
            scenario.display()
        )),
        "{script}"
    );
    assert!(!std::path::Path::new(merged)
        .with_extension("csv.slurm")
        .exists());
    // --slurm needs --out; --shards more than the runs is refused.
    let out = sweep(&["--slurm"]);
    assert_eq!(out.status.code(), Some(2));
    let e = err(&sweep(&["--slurm", "--shards", "7", "--out", merged]));
    assert!(e.contains("--shards 7: the sweep has 6 run(s)"), "{e}");
}
