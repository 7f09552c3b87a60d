//! Part files: the block of rows one shard writes (`--shard I/M --out PART`), with a small
//! manifest beside it (`PART.manifest.json`) that says which sweep and which runs the rows
//! are, and how many bytes they take with their SHA-256. The CSV itself stays plain, so
//! `cat` of the parts in shard order is still the single-machine table; the manifest lets
//! [`merge`] refuse parts of another sweep, a missing, repeated or overlapping shard, and a
//! part cut short or changed after it was written.
//!
//! The manifest is written last (to a temporary name, then renamed), after the CSV is
//! flushed and synced: a part without one did not finish. A shard that starts removes any
//! manifest left at its path first, so an old manifest never vouches for new rows.
//!
//! The sweep's identity ([`fingerprint`]) is a hash of what decides the table's bytes: the
//! harness version, the base scenario's file name and contents, the settings and their
//! values, the seeds, the backend and FMU overrides, and whether a header is written; not
//! the directories (shards may run on machines with other checkout paths).

use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::fly::FlyOptions;
use super::plan::{Plan, Shard};
use crate::scenario::Backend;

/// The value of [`Manifest::format`].
pub const FORMAT: &str = "harness-sweep-part/1";

/// What a finished shard says about its CSV.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    /// [`fingerprint`] of the sweep.
    pub sweep: String,
    /// 1-based shard index and the number of shards.
    pub shard: usize,
    pub shards: usize,
    /// Runs of the whole sweep, and this shard's `[first_run, end_run)`.
    pub runs: usize,
    pub first_run: usize,
    pub end_run: usize,
    /// Whether the CSV starts with the header line (shard 1 unless `--no-header`).
    pub header: bool,
    /// Runs whose `error` column is filled.
    pub failed_runs: usize,
    pub bytes: u64,
    pub sha256: String,
}

/// Where the manifest of part `csv` lives.
pub fn manifest_path(csv: &Path) -> PathBuf {
    let mut name = csv.as_os_str().to_owned();
    name.push(".manifest.json");
    PathBuf::from(name)
}

/// The identity of a sweep, as a hex SHA-256 (see the module docs for what goes in).
pub fn fingerprint(plan: &Plan, fly: &FlyOptions, header: bool) -> Result<String, String> {
    let contents = std::fs::read(&plan.scenario_file)
        .map_err(|e| format!("cannot read {}: {e}", plan.scenario_file.display()))?;
    let mut h = Sha256::new();
    let mut field = |name: &str, value: &[u8]| {
        h.update(name.as_bytes());
        h.update((value.len() as u64).to_le_bytes());
        h.update(value);
    };
    field("harness", env!("CARGO_PKG_VERSION").as_bytes());
    let file_name = plan.scenario_file.file_name().unwrap_or_default();
    field("scenario-name", file_name.as_encoded_bytes());
    field("scenario", &contents);
    for axis in &plan.axes {
        field("axis", axis.names.join("\u{1f}").as_bytes());
        for step in &axis.steps {
            let texts: Vec<&str> = step.iter().map(|v| v.text.as_str()).collect();
            field("step", texts.join("\u{1f}").as_bytes());
        }
    }
    let seeds: Vec<String> = plan.seeds.iter().map(u64::to_string).collect();
    field("seeds", seeds.join(",").as_bytes());
    let backend = match fly.backend {
        None => "scenario",
        Some(Backend::Fmu) => "fmu",
        Some(Backend::Native) => "native",
    };
    field("backend", backend.as_bytes());
    let fmu = fly.fmu.as_ref().and_then(|p| p.file_name());
    field("fmu", fmu.unwrap_or_default().as_encoded_bytes());
    field("header", &[u8::from(header)]);
    Ok(hex(&h.finalize()))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 and length of a file's bytes.
fn digest_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut file = File::open(path)?;
    let mut h = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        h.update(&buffer[..n]);
        bytes += n as u64;
    }
    Ok((bytes, hex(&h.finalize())))
}

/// Remove the manifest of `csv` if there is one (before a shard writes `csv` anew).
pub fn forget(csv: &Path) -> Result<(), String> {
    match std::fs::remove_file(manifest_path(csv)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(format!(
            "cannot remove the old manifest {}: {e}",
            manifest_path(csv).display()
        )),
        _ => Ok(()),
    }
}

/// What a shard knows when its CSV is complete.
pub struct Finished<'a> {
    pub sweep: &'a str,
    pub shard: Shard,
    pub runs: usize,
    pub header: bool,
    pub failed_runs: usize,
}

/// Sync `csv` and write its manifest beside it.
#[expect(
    clippy::expect_used,
    reason = "a manifest of plain fields always serializes"
)]
pub fn write_manifest(csv: &Path, done: &Finished) -> Result<(), String> {
    let at = |e: std::io::Error| format!("{}: {e}", csv.display());
    File::open(csv).and_then(|f| f.sync_all()).map_err(at)?;
    let (bytes, sha256) = digest_file(csv).map_err(at)?;
    let range = done.shard.range(done.runs);
    let manifest = Manifest {
        format: FORMAT.into(),
        sweep: done.sweep.to_owned(),
        shard: done.shard.index,
        shards: done.shard.count,
        runs: done.runs,
        first_run: range.start,
        end_run: range.end,
        header: done.header,
        failed_runs: done.failed_runs,
        bytes,
        sha256,
    };
    let path = manifest_path(csv);
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".tmp");
    let temporary = PathBuf::from(temporary);
    let text = serde_json::to_string_pretty(&manifest).expect("a manifest serializes") + "\n";
    let write = || -> std::io::Result<()> {
        let mut f = File::create(&temporary)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&temporary, &path)
    };
    write().map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// A part whose CSV matches its manifest.
#[derive(Clone, Debug)]
pub struct Part {
    pub csv: PathBuf,
    pub manifest: Manifest,
}

/// Read the manifest of `csv` and check the CSV against it. The error names the file and
/// says what is wrong (no manifest: the shard did not finish; a size or hash mismatch).
pub fn read(csv: &Path) -> Result<Part, String> {
    let name = csv.display();
    let meta = std::fs::metadata(csv).map_err(|e| format!("part {name}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("part {name}: not a file"));
    }
    let mpath = manifest_path(csv);
    let text = match std::fs::read_to_string(&mpath) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(format!(
                "part {name} is incomplete: it has no manifest {} (the shard did not finish)",
                mpath.display()
            ))
        }
        Err(e) => return Err(format!("cannot read {}: {e}", mpath.display())),
    };
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a part manifest: {e}", mpath.display()))?;
    if manifest.format != FORMAT {
        return Err(format!(
            "{}: format `{}`, expected `{FORMAT}`",
            mpath.display(),
            manifest.format
        ));
    }
    let (bytes, sha256) = digest_file(csv).map_err(|e| format!("part {name}: {e}"))?;
    if bytes < manifest.bytes {
        return Err(format!(
            "part {name} is truncated: {bytes} bytes, its manifest says {}",
            manifest.bytes
        ));
    }
    if bytes != manifest.bytes || sha256 != manifest.sha256 {
        return Err(format!(
            "part {name} does not match its manifest ({bytes} bytes, manifest {}; content changed after the shard wrote it)",
            manifest.bytes
        ));
    }
    Ok(Part {
        csv: csv.to_path_buf(),
        manifest,
    })
}

/// What a merge wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Merged {
    pub runs: usize,
    pub shards: usize,
    pub failed_runs: usize,
}

/// Check that `parts` are every shard of one sweep exactly once, and concatenate them in
/// shard order into `out` (written to a temporary file beside it, then renamed).
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Merged, String> {
    if parts.is_empty() {
        return Err("no parts to merge".into());
    }
    let mut read_parts = parts
        .iter()
        .map(|p| read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let first = read_parts[0].clone();
    for p in &read_parts[1..] {
        let (a, b) = (&first.manifest, &p.manifest);
        if a.sweep != b.sweep || a.runs != b.runs || a.shards != b.shards {
            return Err(format!(
                "parts {} and {} belong to different sweeps ({} runs in {} shards vs {} runs in {} shards{})",
                first.csv.display(),
                p.csv.display(),
                a.runs,
                a.shards,
                b.runs,
                b.shards,
                if a.sweep != b.sweep { ", other scenario, settings or seeds" } else { "" }
            ));
        }
    }
    read_parts.sort_by_key(|p| p.manifest.shard);
    for pair in read_parts.windows(2) {
        if pair[0].manifest.shard == pair[1].manifest.shard {
            return Err(format!(
                "parts {} and {} are both shard {}/{}",
                pair[0].csv.display(),
                pair[1].csv.display(),
                pair[0].manifest.shard,
                pair[0].manifest.shards
            ));
        }
    }
    let count = first.manifest.shards;
    let runs = first.manifest.runs;
    let mut next_run = 0;
    let mut given = read_parts.iter().peekable();
    for index in 1..=count {
        let expected = Shard { index, count }.range(runs);
        match given.peek() {
            Some(p) if p.manifest.shard == index => {
                let m = &p.manifest;
                if m.first_run != expected.start || m.end_run != expected.end {
                    return Err(format!(
                        "part {} holds runs {}..{}, but shard {index}/{count} of {runs} runs is {}..{}",
                        p.csv.display(),
                        m.first_run,
                        m.end_run,
                        expected.start,
                        expected.end
                    ));
                }
                next_run = m.end_run;
                given.next();
            }
            _ => {
                return Err(format!(
                "shard {index}/{count} (runs {}..{}) is missing: none of the parts given is it{}",
                expected.start,
                expected.end,
                like_sibling(&first.csv, index, count)
            ))
            }
        }
    }
    debug_assert_eq!(next_run, runs);
    if let Some(p) = read_parts.iter().find(|p| p.manifest.shard > count) {
        return Err(format!(
            "part {} says shard {}/{count}",
            p.csv.display(),
            p.manifest.shard
        ));
    }
    let temporary = out.with_file_name(format!(
        ".{}.merging",
        out.file_name().unwrap_or_default().to_string_lossy()
    ));
    let write = || -> std::io::Result<()> {
        let mut file = std::io::BufWriter::new(File::create(&temporary)?);
        for p in &read_parts {
            std::io::copy(&mut File::open(&p.csv)?, &mut file)?;
        }
        file.into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))?
            .sync_all()?;
        std::fs::rename(&temporary, out)
    };
    write().map_err(|e| {
        std::fs::remove_file(&temporary).ok();
        format!("cannot write {}: {e}", out.display())
    })?;
    Ok(Merged {
        runs,
        shards: count,
        failed_runs: read_parts.iter().map(|p| p.manifest.failed_runs).sum(),
    })
}

/// ` (expected DIR/part-0003-of-0004.csv)` when `sample` is named as [`part_path`] names parts.
fn like_sibling(sample: &Path, index: usize, count: usize) -> String {
    let dir = sample.parent().unwrap_or(Path::new(""));
    let expected = part_path(dir, Shard { index, count });
    let same_pattern = sample
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("part-") && n.ends_with(&format!("-of-{count:04}.csv")));
    if same_pattern {
        format!(" (expected {})", expected.display())
    } else {
        String::new()
    }
}

/// The part file of `shard` in a work directory: `DIR/part-0003-of-0004.csv`.
pub fn part_path(dir: &Path, shard: Shard) -> PathBuf {
    dir.join(format!("part-{:04}-of-{:04}.csv", shard.index, shard.count))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_part(dir: &Path, shard: Shard, runs: usize, sweep: &str, rows: &str) -> PathBuf {
        let csv = part_path(dir, shard);
        std::fs::write(&csv, rows).unwrap();
        write_manifest(
            &csv,
            &Finished {
                sweep,
                shard,
                runs,
                header: shard.index == 1,
                failed_runs: 0,
            },
        )
        .unwrap();
        csv
    }

    #[test]
    fn parts_merge_in_shard_order_and_bad_sets_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let s = |index| Shard { index, count: 3 };
        // 5 runs in 3 shards: [0, 1), [1, 3), [3, 5).
        let p1 = write_part(d, s(1), 5, "a", "h\n0\n");
        let p2 = write_part(d, s(2), 5, "a", "1\n2\n");
        let p3 = write_part(d, s(3), 5, "a", "3\n4\n");
        let out = d.join("all.csv");
        let merged = merge(&[p3.clone(), p1.clone(), p2.clone()], &out).unwrap();
        assert_eq!(merged.runs, 5);
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "h\n0\n1\n2\n3\n4\n");

        let e = merge(&[p1.clone(), p3.clone()], &out).unwrap_err();
        assert!(e.contains("shard 2/3 (runs 1..3) is missing"), "{e}");
        assert!(e.contains("part-0002-of-0003.csv"), "{e}");
        let e = merge(&[p1.clone(), p2.clone(), p2.clone(), p3.clone()], &out).unwrap_err();
        assert!(e.contains("are both shard 2/3"), "{e}");

        let other = tempfile::tempdir().unwrap();
        let q2 = write_part(other.path(), s(2), 5, "b", "1\n2\n");
        let e = merge(&[p1.clone(), q2, p3.clone()], &out).unwrap_err();
        assert!(e.contains("belong to different sweeps"), "{e}");

        std::fs::write(&p2, "1\n").unwrap();
        let e = merge(&[p1.clone(), p2.clone(), p3.clone()], &out).unwrap_err();
        assert!(
            e.contains("part-0002-of-0003.csv is truncated: 2 bytes"),
            "{e}"
        );
        std::fs::write(&p2, "1\n3\n").unwrap();
        let e = merge(&[p1.clone(), p2.clone(), p3.clone()], &out).unwrap_err();
        assert!(e.contains("does not match its manifest"), "{e}");
        std::fs::remove_file(manifest_path(&p2)).unwrap();
        let e = merge(&[p1, p2, p3], &out).unwrap_err();
        assert!(e.contains("is incomplete: it has no manifest"), "{e}");
        // The failed merges left the first result alone.
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "h\n0\n1\n2\n3\n4\n");
    }
}
