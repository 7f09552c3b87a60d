//! Shared by the harness's integration tests: the workspace root, the packed FMUs (built when
//! missing), a native run of a scenario read back from its `summary.json`, and the rows of a
//! `timeseries.csv`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::run::setup::{run_scenario, RunOptions};
use harness::scenario::{Backend, Scenario};

/// The workspace root (where `models/` is).
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// `<target dir>/fmu/FILE`, packed by `cargo run --release -p PACKAGE --bin BIN` when missing.
pub fn packed_fmu(package: &str, bin: &str, file: &str) -> PathBuf {
    let root = workspace();
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), |d| root.join(d));
    let fmu = target.join("fmu").join(file);
    if !fmu.exists() {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = Command::new(cargo)
            .current_dir(&root)
            .args(["run", "--release", "-p", package, "--bin", bin])
            .status()
            .unwrap();
        assert!(
            status.success() && fmu.exists(),
            "could not pack {}",
            fmu.display()
        );
    }
    fmu
}

/// The controller FMU (groups of up to 16).
pub fn controller_fmu() -> PathBuf {
    packed_fmu("controller_fmu", "pack", "FormationController.fmu")
}

/// Fly `scenario` with the native controllers into `dir`; its `summary.json`.
pub fn run_native(scenario: &Scenario, dir: &Path) -> serde_json::Value {
    let options = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        backend: Some(Backend::Native),
        ..RunOptions::default()
    };
    run_scenario(scenario, &options).unwrap_or_else(|e| panic!("{e}"));
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Rows of the timeseries at `path` as (time, vehicle, the named columns), each named cell
/// read by `cell` ([`number`] or [`number_or_nan`]).
pub fn rows(path: &Path, names: &[&str], cell: fn(&str) -> f64) -> Vec<(f64, usize, Vec<f64>)> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let index: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == *n).unwrap())
        .collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[0].parse().unwrap(),
                r[1].parse().unwrap(),
                index.iter().map(|&i| cell(&r[i])).collect(),
            )
        })
        .collect()
}

/// A cell that must hold a number.
pub fn number(cell: &str) -> f64 {
    cell.parse().unwrap()
}

/// A cell that holds a number or is empty (NaN).
pub fn number_or_nan(cell: &str) -> f64 {
    cell.parse().unwrap_or(f64::NAN)
}

/// What the logged poses of a submarine run say about the hulls: the deepest overlap of two
/// hull capsules in any logged sample (m; negative: the smallest gap), and the pairs (i < j)
/// whose hulls came within `touch` metres of each other in some sample, and per vehicle that
/// did the last logged time (s) at which it was.
pub struct HullContacts {
    pub deepest_overlap: f64,
    pub touching_pairs: std::collections::BTreeSet<(usize, usize)>,
    pub last_touch: std::collections::BTreeMap<usize, f64>,
}

/// [`HullContacts`] of the `timeseries.csv` at `path`, with the capsule of the vehicle file
/// `vehicle` (radius half the larger of width and height, end to end the hull length, along
/// the nose, about the centre of mass), computed here from the logged x, y, depth, pitch and
/// yaw, independently of the plant.
pub fn hull_contacts(path: &Path, vehicle: &Path, touch: f64) -> HullContacts {
    let p = plant::vehicle::VehicleParams::from_file(vehicle).unwrap();
    let radius = 0.5 * p.width.max(p.height);
    let half = 0.5 * p.length - radius;
    // Per logged time: (vehicle, centre, nose direction).
    type Pose = (usize, [f64; 3], [f64; 3]);
    let mut by_time: std::collections::BTreeMap<u64, Vec<Pose>> = Default::default();
    for (t, k, v) in rows(path, &["x", "y", "depth", "pitch", "yaw"], number) {
        let (pitch, yaw) = (v[3], v[4]);
        let axis = [
            yaw.cos() * pitch.cos(),
            yaw.sin() * pitch.cos(),
            -pitch.sin(),
        ];
        by_time
            .entry(t.to_bits())
            .or_default()
            .push((k, [v[0], v[1], v[2]], axis));
    }
    let dot = |u: [f64; 3], w: [f64; 3]| u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
    // Distance of the axis segments c + s d, |s| <= half: alternating projection, which
    // settles on the closest points of two segments in a few rounds.
    let segment_distance = |(ca, da): ([f64; 3], [f64; 3]), (cb, db): ([f64; 3], [f64; 3])| {
        let r: [f64; 3] = std::array::from_fn(|i| ca[i] - cb[i]);
        let (mut s, mut t) = (0.0_f64, 0.0_f64);
        for _ in 0..20 {
            s = (t * dot(db, da) - dot(r, da)).clamp(-half, half);
            t = (s * dot(da, db) + dot(r, db)).clamp(-half, half);
        }
        let d: [f64; 3] = std::array::from_fn(|i| r[i] + s * da[i] - t * db[i]);
        dot(d, d).sqrt()
    };
    let mut out = HullContacts {
        deepest_overlap: f64::NEG_INFINITY,
        touching_pairs: Default::default(),
        last_touch: Default::default(),
    };
    for (&time, sample) in &by_time {
        for (a, &(i, ci, di)) in sample.iter().enumerate() {
            for &(j, cj, dj) in &sample[a + 1..] {
                let overlap = 2.0 * radius - segment_distance((ci, di), (cj, dj));
                out.deepest_overlap = out.deepest_overlap.max(overlap);
                if overlap > -touch {
                    out.touching_pairs.insert((i.min(j), i.max(j)));
                    for k in [i, j] {
                        out.last_touch.insert(k, f64::from_bits(time));
                    }
                }
            }
        }
    }
    out
}
