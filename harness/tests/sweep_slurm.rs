//! `harness sweep --slurm` on a real Slurm: a one-node cluster that `scripts/local-slurm.sh`
//! brings up in a temporary state directory (installing Debian's slurm-wlm and munge when
//! missing) and takes down again when the test ends, passed or not (a drop guard).
//!
//! A 12-run submarine sweep over 4 shards must give the bytes of the single-machine sweep;
//! then a task that cannot write its part and a task cancelled on purpose must be reported
//! (state, exit code, log), and `--resume` must run only those two shards again. Under
//! `CI=true` a cluster that cannot be brought up is a failure; elsewhere the test says it
//! skipped.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use support::workspace;

const SCENARIO: &str = "models/scenarios/fig4_2_parallel_sub.toml";

/// The cluster of one test; `down` on drop.
struct Cluster {
    _parent: tempfile::TempDir,
    state: PathBuf,
    conf: String,
}

impl Cluster {
    fn up() -> Option<Self> {
        let parent = tempfile::tempdir().unwrap();
        let state = parent.path().join("slurm");
        let out = Command::new(workspace().join("scripts/local-slurm.sh"))
            .arg("up")
            .env("LOCAL_SLURM_DIR", &state)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let conf = stdout
            .lines()
            .find_map(|l| l.strip_prefix("SLURM_CONF="))
            .map(str::to_owned);
        let cluster = Self {
            _parent: parent,
            state,
            conf: conf.clone().unwrap_or_default(),
        };
        match conf {
            Some(_) if out.status.success() => Some(cluster),
            _ => {
                let why = String::from_utf8_lossy(&out.stderr);
                if std::env::var("CI").as_deref() == Ok("true") {
                    panic!("under CI=true a local Slurm must come up: {why}");
                }
                eprintln!("SKIPPED: scripts/local-slurm.sh up failed: {why}");
                None
            }
        }
    }

    fn pids(&self) -> Vec<u32> {
        ["munged", "slurmctld", "slurmd"]
            .iter()
            .filter_map(|d| std::fs::read_to_string(self.state.join(format!("run/{d}.pid"))).ok())
            .filter_map(|t| t.trim().parse().ok())
            .collect()
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn down(&self) {
        let out = Command::new(workspace().join("scripts/local-slurm.sh"))
            .arg("down")
            .env("LOCAL_SLURM_DIR", &self.state)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.state.exists() {
            self.down();
        }
    }
}

fn harness(cluster: &Cluster, args: &[&str]) -> Command {
    let mut c = cluster.command(env!("CARGO_BIN_EXE_harness"));
    c.current_dir(workspace()).args(args);
    c
}

/// The sweep: 2 gains x 6 seeds of 30 s submarine runs, plus `extra`.
fn sweep_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        SCENARIO,
        "--seeds",
        "1..7",
        "--set",
        "K=-1,-0.5",
        "--set",
        "duration=30",
    ];
    args.extend_from_slice(extra);
    args
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn a_sweep_through_slurm_is_the_single_machine_table_and_failed_shards_resume() {
    let Some(cluster) = Cluster::up() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let text = |p: &Path| p.to_str().unwrap().to_owned();

    let single = path("single.csv");
    let started = Instant::now();
    ok(&harness(
        &cluster,
        &sweep_args(&["--jobs", "2", "--out", &text(&single)]),
    )
    .output()
    .unwrap());
    let single_s = started.elapsed().as_secs_f64();
    let expected = std::fs::read(&single).unwrap();
    assert_eq!(
        String::from_utf8_lossy(&expected).lines().count(),
        13,
        "a header and 12 rows"
    );

    // Through Slurm: one job array of 4 tasks.
    let merged = path("slurm.csv");
    let started = Instant::now();
    let log = ok(&harness(
        &cluster,
        &sweep_args(&[
            "--slurm",
            "--shards",
            "4",
            "--out",
            &text(&merged),
            "--slurm-poll",
            "0.2",
        ]),
    )
    .output()
    .unwrap());
    let slurm_s = started.elapsed().as_secs_f64();
    eprintln!("12-run sweep: {single_s:.2} s on one machine (2 workers), {slurm_s:.2} s through the local Slurm (4 shards)");
    assert!(log.contains("(array 0-3): all 4 shards, 12 runs"), "{log}");
    assert!(
        log.contains("0 pending, 0 running, 4 done, 0 failed (of 4 tasks)"),
        "{log}"
    );
    assert_eq!(std::fs::read(&merged).unwrap(), expected);

    // `harness sweep merge` of the parts gives the same bytes; a missing part is named.
    let work = path("slurm.csv.slurm");
    let part = |i: usize| work.join(format!("part-{i:04}-of-0004.csv"));
    let remerged = path("remerged.csv");
    let mut args = vec!["sweep".to_owned(), "merge".to_owned()];
    args.extend([4, 2, 3, 1].map(|i| text(&part(i))));
    args.extend(["--out".to_owned(), text(&remerged)]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&harness(&cluster, &args).output().unwrap());
    assert_eq!(std::fs::read(&remerged).unwrap(), expected);
    let out = harness(
        &cluster,
        &[
            "sweep",
            "merge",
            &text(&part(1)),
            &text(&part(2)),
            &text(&part(4)),
            "--out",
            &text(&path("gap.csv")),
        ],
    )
    .output()
    .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("shard 3/4 (runs 6..9) is missing") && e.contains("part-0003-of-0004.csv"),
        "{e}"
    );

    // Two failures on purpose: the job is held at submission; shard 2's part path is made a
    // directory (its task fails writing it), array task 3 (shard 4) is cancelled; released.
    let broken = path("broken.csv");
    let work = path("broken.csv.slurm");
    let child = harness(
        &cluster,
        &sweep_args(&[
            "--slurm",
            "--shards",
            "4",
            "--out",
            &text(&broken),
            "--slurm-poll",
            "0.2",
            "--slurm-arg=--hold",
        ]),
    )
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let id_file = work.join("job-id");
    let deadline = Instant::now() + Duration::from_secs(30);
    while !id_file.exists() {
        assert!(Instant::now() < deadline, "no job id after 30 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    let id = std::fs::read_to_string(&id_file).unwrap().trim().to_owned();
    std::fs::create_dir(work.join("part-0002-of-0004.csv")).unwrap();
    let status = cluster
        .command("scancel")
        .arg(format!("{id}_3"))
        .status()
        .unwrap();
    assert!(status.success());
    let status = cluster
        .command("scontrol")
        .args(["release", &id])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!(
            "shard 2/4 (array task {id}_1) failed: FAILED, exit code 1:0"
        )),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "its log {} ends:",
            work.join("logs/task-1.log").display()
        )),
        "{e}"
    );
    assert!(
        e.contains("part-0002-of-0004.csv") && e.contains("Is a directory"),
        "{e}"
    );
    assert!(
        e.contains(&format!("shard 4/4 (array task {id}_3) failed: "))
            && e.contains("task-3.log: the task did not start"),
        "{e}"
    );
    assert!(e.contains("2 of 4 shard(s) failed"), "{e}");
    assert!(e.contains("--resume"), "{e}");
    assert!(!broken.exists(), "no table from an incomplete sweep");

    // --resume runs shards 2 and 4 only.
    std::fs::remove_dir(work.join("part-0002-of-0004.csv")).unwrap();
    let kept = [1, 3].map(|i| mtime(&work.join(format!("part-{i:04}-of-0004.csv"))));
    let log = ok(&harness(
        &cluster,
        &sweep_args(&[
            "--slurm",
            "--shards",
            "4",
            "--out",
            &text(&broken),
            "--slurm-poll",
            "0.2",
            "--resume",
        ]),
    )
    .output()
    .unwrap());
    assert!(log.contains("(array 1,3): shards 2, 4 of 4"), "{log}");
    assert_eq!(
        [1, 3].map(|i| mtime(&work.join(format!("part-{i:04}-of-0004.csv")))),
        kept
    );
    assert_eq!(std::fs::read(&broken).unwrap(), expected);

    // Down: every daemon it started has stopped.
    let pids = cluster.pids();
    assert_eq!(pids.len(), 3);
    cluster.down();
    for pid in pids {
        assert!(
            !Path::new(&format!("/proc/{pid}")).exists(),
            "daemon {pid} still runs"
        );
    }
}
