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
    /// The manifest's format tag.
    pub format: String,
    /// [`fingerprint`] of the sweep.
    pub sweep: String,
    /// 1-based shard index and the number of shards.
    pub shard: usize,
    /// The number of shards.
    pub shards: usize,
    /// Runs of the whole sweep, and this shard's `[first_run, end_run)`.
    pub runs: usize,
    /// This shard's first run.
    pub first_run: usize,
    /// The run after this shard's last.
    pub end_run: usize,
    /// Whether the CSV starts with the header line (shard 1 unless `--no-header`).
    pub header: bool,
    /// Runs whose `error` column is filled.
    pub failed_runs: usize,
    /// The CSV's size.
    pub bytes: u64,
    /// The CSV's SHA-256, hex.
    pub sha256: String,
}

/// Where the manifest of part `csv` lives.
pub fn manifest_path(csv: &Path) -> PathBuf {
    let mut name = csv.as_os_str().to_owned();
    name.push(".manifest.json");
    PathBuf::from(name)
}

/// Why a shard's manifest cannot be written, or parts cannot be merged. Every message names
/// the file (the part, its manifest or the merged table).
#[derive(Debug, thiserror::Error)]
pub enum PartError {
    /// A file that cannot be read.
    #[error("cannot read {}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A file that cannot be written (the manifest, or the merged table).
    #[error("cannot write {}: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The old manifest that cannot be removed before a shard writes anew.
    #[error("cannot remove the old manifest {}: {error}", path.display())]
    Forget {
        /// The manifest.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A shard's table that cannot be synced or hashed.
    #[error("{}: {error}", csv.display())]
    Sync {
        /// The table.
        csv: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A part that cannot be inspected.
    #[error("part {}: {error}", csv.display())]
    Part {
        /// The part.
        csv: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A part that is not a file.
    #[error("part {}: not a file", .0.display())]
    NotAFile(PathBuf),
    /// A part without a manifest: its shard did not finish.
    #[error("part {} is incomplete: it has no manifest {} (the shard did not finish)", csv.display(), manifest.display())]
    NoManifest {
        /// The part.
        csv: PathBuf,
        /// Where its manifest would be.
        manifest: PathBuf,
    },
    /// A manifest that does not parse.
    #[error("{}: not a part manifest: {error}", path.display())]
    NotAManifest {
        /// The manifest.
        path: PathBuf,
        /// The parser's message.
        error: serde_json::Error,
    },
    /// A manifest of another format.
    #[error("{}: format `{format}`, expected `{FORMAT}`", path.display())]
    Format {
        /// The manifest.
        path: PathBuf,
        /// Its format.
        format: String,
    },
    /// A part shorter than its manifest says.
    #[error("part {} is truncated: {bytes} bytes, its manifest says {expected}", csv.display())]
    Truncated {
        /// The part.
        csv: PathBuf,
        /// Its size.
        bytes: u64,
        /// The manifest's size.
        expected: u64,
    },
    /// A part whose size or hash differs from its manifest's.
    #[error("part {} does not match its manifest ({bytes} bytes, manifest {expected}; content changed after the shard wrote it)", csv.display())]
    Changed {
        /// The part.
        csv: PathBuf,
        /// Its size.
        bytes: u64,
        /// The manifest's size.
        expected: u64,
    },
    /// `merge` without parts.
    #[error("no parts to merge")]
    NoParts,
    /// Parts of different sweeps.
    #[error("parts {} and {} belong to different sweeps ({} runs in {} shards vs {} runs in {} shards{})", a.display(), b.display(), a_runs, a_shards, b_runs, b_shards, if *other_sweep { ", other scenario, settings or seeds" } else { "" })]
    DifferentSweeps {
        /// One part.
        a: PathBuf,
        /// The other.
        b: PathBuf,
        /// Runs of the first's sweep.
        a_runs: usize,
        /// Its shards.
        a_shards: usize,
        /// Runs of the second's sweep.
        b_runs: usize,
        /// Its shards.
        b_shards: usize,
        /// The sweeps' fingerprints differ.
        other_sweep: bool,
    },
    /// Two parts of one shard.
    #[error("parts {} and {} are both shard {shard}/{shards}", a.display(), b.display())]
    SameShard {
        /// One part.
        a: PathBuf,
        /// The other.
        b: PathBuf,
        /// The shard.
        shard: usize,
        /// Of so many.
        shards: usize,
    },
    /// A part whose runs are not its shard's.
    #[error("part {} holds runs {first}..{end}, but shard {index}/{count} of {runs} runs is {start}..{expected_end}", csv.display())]
    WrongRuns {
        /// The part.
        csv: PathBuf,
        /// Its first run.
        first: usize,
        /// Its end run.
        end: usize,
        /// The shard.
        index: usize,
        /// Of so many.
        count: usize,
        /// Runs of the sweep.
        runs: usize,
        /// The shard's first run.
        start: usize,
        /// The shard's end run.
        expected_end: usize,
    },
    /// A shard no part is.
    #[error("shard {index}/{count} (runs {start}..{end}) is missing: none of the parts given is it{hint}")]
    MissingShard {
        /// The shard.
        index: usize,
        /// Of so many.
        count: usize,
        /// Its first run.
        start: usize,
        /// Its end run.
        end: usize,
        /// ` (expected PATH)`, when the parts are named as `part_path` names them.
        hint: String,
    },
    /// A part that claims a shard beyond the count.
    #[error("part {} says shard {shard}/{count}", csv.display())]
    ShardBeyond {
        /// The part.
        csv: PathBuf,
        /// Its shard.
        shard: usize,
        /// The count.
        count: usize,
    },
}

/// The identity of a sweep, as a hex SHA-256 (see the module docs for what goes in).
pub fn fingerprint(plan: &Plan, fly: &FlyOptions, header: bool) -> Result<String, PartError> {
    let contents = std::fs::read(&plan.scenario_file).map_err(|error| PartError::Read {
        path: plan.scenario_file.clone(),
        error,
    })?;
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
pub fn forget(csv: &Path) -> Result<(), PartError> {
    match std::fs::remove_file(manifest_path(csv)) {
        Err(error) if error.kind() != std::io::ErrorKind::NotFound => Err(PartError::Forget {
            path: manifest_path(csv),
            error,
        }),
        _ => Ok(()),
    }
}

/// What a shard knows when its CSV is complete.
pub struct Finished<'a> {
    /// The sweep's [`fingerprint`].
    pub sweep: &'a str,
    /// Which shard.
    pub shard: Shard,
    /// Runs of the whole sweep.
    pub runs: usize,
    /// The CSV starts with the header line.
    pub header: bool,
    /// Runs whose `error` column is filled.
    pub failed_runs: usize,
}

/// Sync `csv` and write its manifest beside it.
#[expect(
    clippy::expect_used,
    reason = "a manifest of plain fields always serializes"
)]
pub fn write_manifest(csv: &Path, done: &Finished) -> Result<(), PartError> {
    let at = |error| PartError::Sync {
        csv: csv.to_path_buf(),
        error,
    };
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
    write().map_err(|error| PartError::Write { path, error })
}

/// A part whose CSV matches its manifest.
#[derive(Clone, Debug)]
pub struct Part {
    /// The part's CSV.
    pub csv: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
}

/// Read the manifest of `csv` and check the CSV against it. The error names the file and
/// says what is wrong (no manifest: the shard did not finish; a size or hash mismatch).
pub fn read(csv: &Path) -> Result<Part, PartError> {
    let part = |error| PartError::Part {
        csv: csv.to_path_buf(),
        error,
    };
    let meta = std::fs::metadata(csv).map_err(part)?;
    if !meta.is_file() {
        return Err(PartError::NotAFile(csv.to_path_buf()));
    }
    let mpath = manifest_path(csv);
    let text = match std::fs::read_to_string(&mpath) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(PartError::NoManifest {
                csv: csv.to_path_buf(),
                manifest: mpath,
            })
        }
        Err(error) => return Err(PartError::Read { path: mpath, error }),
    };
    let manifest: Manifest =
        serde_json::from_str(&text).map_err(|error| PartError::NotAManifest {
            path: mpath.clone(),
            error,
        })?;
    if manifest.format != FORMAT {
        return Err(PartError::Format {
            path: mpath,
            format: manifest.format,
        });
    }
    let (bytes, sha256) = digest_file(csv).map_err(part)?;
    if bytes < manifest.bytes {
        return Err(PartError::Truncated {
            csv: csv.to_path_buf(),
            bytes,
            expected: manifest.bytes,
        });
    }
    if bytes != manifest.bytes || sha256 != manifest.sha256 {
        return Err(PartError::Changed {
            csv: csv.to_path_buf(),
            bytes,
            expected: manifest.bytes,
        });
    }
    Ok(Part {
        csv: csv.to_path_buf(),
        manifest,
    })
}

/// What a merge wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Merged {
    /// Runs in the merged table.
    pub runs: usize,
    /// Shards merged.
    pub shards: usize,
    /// Runs whose `error` column is filled.
    pub failed_runs: usize,
}

/// Check that `parts` are every shard of one sweep exactly once, and concatenate them in
/// shard order into `out` (written to a temporary file beside it, then renamed).
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<Merged, PartError> {
    if parts.is_empty() {
        return Err(PartError::NoParts);
    }
    let mut read_parts = parts
        .iter()
        .map(|p| read(p))
        .collect::<Result<Vec<_>, _>>()?;
    let first = read_parts[0].clone();
    for p in &read_parts[1..] {
        let (a, b) = (&first.manifest, &p.manifest);
        if a.sweep != b.sweep || a.runs != b.runs || a.shards != b.shards {
            return Err(PartError::DifferentSweeps {
                a: first.csv.clone(),
                b: p.csv.clone(),
                a_runs: a.runs,
                a_shards: a.shards,
                b_runs: b.runs,
                b_shards: b.shards,
                other_sweep: a.sweep != b.sweep,
            });
        }
    }
    read_parts.sort_by_key(|p| p.manifest.shard);
    for pair in read_parts.windows(2) {
        if pair[0].manifest.shard == pair[1].manifest.shard {
            return Err(PartError::SameShard {
                a: pair[0].csv.clone(),
                b: pair[1].csv.clone(),
                shard: pair[0].manifest.shard,
                shards: pair[0].manifest.shards,
            });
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
                    return Err(PartError::WrongRuns {
                        csv: p.csv.clone(),
                        first: m.first_run,
                        end: m.end_run,
                        index,
                        count,
                        runs,
                        start: expected.start,
                        expected_end: expected.end,
                    });
                }
                next_run = m.end_run;
                given.next();
            }
            _ => {
                return Err(PartError::MissingShard {
                    index,
                    count,
                    start: expected.start,
                    end: expected.end,
                    hint: like_sibling(&first.csv, index, count),
                })
            }
        }
    }
    debug_assert_eq!(next_run, runs);
    if let Some(p) = read_parts.iter().find(|p| p.manifest.shard > count) {
        return Err(PartError::ShardBeyond {
            csv: p.csv.clone(),
            shard: p.manifest.shard,
            count,
        });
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
    write().map_err(|error| {
        std::fs::remove_file(&temporary).ok();
        PartError::Write {
            path: out.to_path_buf(),
            error,
        }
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

        let e = merge(&[p1.clone(), p3.clone()], &out)
            .unwrap_err()
            .to_string();
        assert!(e.contains("shard 2/3 (runs 1..3) is missing"), "{e}");
        assert!(e.contains("part-0002-of-0003.csv"), "{e}");
        let e = merge(&[p1.clone(), p2.clone(), p2.clone(), p3.clone()], &out)
            .unwrap_err()
            .to_string();
        assert!(e.contains("are both shard 2/3"), "{e}");

        let other = tempfile::tempdir().unwrap();
        let q2 = write_part(other.path(), s(2), 5, "b", "1\n2\n");
        let e = merge(&[p1.clone(), q2, p3.clone()], &out)
            .unwrap_err()
            .to_string();
        assert!(e.contains("belong to different sweeps"), "{e}");

        std::fs::write(&p2, "1\n").unwrap();
        let e = merge(&[p1.clone(), p2.clone(), p3.clone()], &out)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("part-0002-of-0003.csv is truncated: 2 bytes"),
            "{e}"
        );
        std::fs::write(&p2, "1\n3\n").unwrap();
        let e = merge(&[p1.clone(), p2.clone(), p3.clone()], &out)
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not match its manifest"), "{e}");
        std::fs::remove_file(manifest_path(&p2)).unwrap();
        let e = merge(&[p1, p2, p3], &out).unwrap_err().to_string();
        assert!(e.contains("is incomplete: it has no manifest"), "{e}");
        // The failed merges left the first result alone.
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "h\n0\n1\n2\n3\n4\n");
    }
}
