//! `replay.html` as a browser shows it: headless Chromium opens the page of a submarine run
//! in the tank with a virtual vehicle at its first and its last frame. The page must say it
//! is ready with the right numbers of frames and vehicles, log no error, and draw the hulls
//! where the run put them: each hull's on-screen displacement (from `data-hulls`) must be the
//! displacement of `timeseries.csv`, on one scale with y up. Screenshots of both frames must
//! differ. Under `CI=true` a missing browser is a failure (scripts/test.sh installs Debian's
//! `chromium`); elsewhere the browser part says it skipped.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use support::workspace;

const SCENARIO: &str = "models/scenarios/fig5_8_virtual_circular.toml";

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(p.into());
    }
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|d| d.join(name))
                    .find(|p| p.is_file())
            })
        })
}

/// Chromium on `url` with `mode` (`--dump-dom` or `--screenshot=FILE`): stdout and the
/// console lines of its log.
fn browse(browser: &Path, profile: &Path, mode: &str, url: &str) -> (String, Vec<String>) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1200,1400",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(mode)
        .arg(url)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains("CONSOLE"))
        .map(str::to_owned)
        .collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// The value of attribute `name` of the dumped `<body>`.
fn body_attribute(dom: &str, name: &str) -> Option<String> {
    let start = dom.find("<body")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_owned())
}

/// Rows' (x, y) at the first and the last logged time.
fn first_and_last(csv: &Path) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let rows = support::rows(csv, &["x", "y"], support::number);
    let t0 = rows[0].0;
    let t1 = rows.last().unwrap().0;
    let at = |t: f64| -> Vec<[f64; 2]> {
        rows.iter()
            .filter(|r| r.0 == t)
            .map(|r| [r.2[0], r.2[1]])
            .collect()
    };
    (at(t0), at(t1))
}

#[test]
fn the_replay_plays_the_run_in_a_browser() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args(["run", SCENARIO, "--quiet", "--out"])
        .arg(&out_dir)
        .status()
        .unwrap();
    assert!(status.success());
    let page = out_dir.join("replay.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: no address outside the page, no external script or style.
    for needle in [
        "http://",
        "https://",
        "<script src",
        "<link",
        "@import",
        "url(",
    ] {
        assert!(!html.contains(needle), "the page holds `{needle}`");
    }
    // 90 s logged at 20 Hz: 1801 samples, all kept (under the 2000-frame limit).
    let (first, last) = first_and_last(&out_dir.join("timeseries.csv"));
    assert_eq!(first.len(), 2, "one submarine and one virtual vehicle");

    let Some(browser) = chromium() else {
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("under CI=true the replay must be checked in Chromium; none found");
        }
        eprintln!("SKIPPED the browser part: no chromium on PATH (scripts/test.sh installs it)");
        return;
    };
    let url = |fragment: &str| format!("file://{}#{fragment}", page.display());
    let mut hulls = Vec::new();
    let mut shots = Vec::new();
    for (i, fragment) in ["frame=0&follow=0", "frame=last&follow=0"]
        .iter()
        .enumerate()
    {
        let profile = dir.path().join(format!("profile{i}"));
        let (dom, console) = browse(&browser, &profile, "--dump-dom", &url(fragment));
        assert!(console.is_empty(), "the page logged: {console:?}");
        let attr = |name: &str| body_attribute(&dom, name);
        assert_eq!(attr("data-ready").as_deref(), Some("true"), "{fragment}");
        assert_eq!(attr("data-errors"), None, "{fragment}");
        assert_eq!(attr("data-frames").as_deref(), Some("1801"));
        assert_eq!(attr("data-vehicles").as_deref(), Some("1"));
        assert_eq!(attr("data-virtual-vehicles").as_deref(), Some("1"));
        let frame: usize = attr("data-frame").unwrap().parse().unwrap();
        assert_eq!(frame, if i == 0 { 0 } else { 1800 });
        let drawn: Vec<[f64; 2]> = attr("data-hulls")
            .unwrap()
            .split(';')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                [x.parse().unwrap(), y.parse().unwrap()]
            })
            .collect();
        assert_eq!(drawn.len(), 2);
        hulls.push(drawn);

        let shot = dir.path().join(format!("frame{i}.png"));
        let profile = dir.path().join(format!("profile-shot{i}"));
        let (_, console) = browse(
            &browser,
            &profile,
            &format!("--screenshot={}", shot.display()),
            &url(fragment),
        );
        assert!(console.is_empty(), "the page logged: {console:?}");
        let bytes = std::fs::read(&shot).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000);
        shots.push(bytes);
    }
    assert_ne!(
        shots[0], shots[1],
        "the first and the last frame look alike"
    );

    // Pixels per metre from each row's displacement: one scale, y up, as in the CSV.
    let mut scales = Vec::new();
    for k in 0..2 {
        let (dx, dy) = (last[k][0] - first[k][0], last[k][1] - first[k][1]);
        let (px, py) = (
            hulls[1][k][0] - hulls[0][k][0],
            hulls[1][k][1] - hulls[0][k][1],
        );
        let world = dx.hypot(dy);
        assert!(world > 1.0, "row {k} moved {world} m");
        // Canvas y points down; pixels are rounded, so allow 1.5 px.
        let scale = px.hypot(py) / world;
        let expected = [dx * scale, -dy * scale];
        assert!(
            (px - expected[0]).abs() < 1.5 && (py - expected[1]).abs() < 1.5,
            "row {k}: drawn ({px}, {py}), the CSV says ({}, {})",
            expected[0],
            expected[1]
        );
        scales.push(scale);
    }
    assert!(
        (scales[0] / scales[1] - 1.0).abs() < 0.02,
        "one scale for every row: {scales:?}"
    );
}
