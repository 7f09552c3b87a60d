//! What a run leaves in its output directory: `timeseries.csv`, `summary.json`, SVG plots and
//! `replay.html`.

pub mod decimate;
pub mod palette;
pub mod plots;
pub(crate) mod replay;
pub mod summary;
pub mod timeseries;

pub use summary::{RunFailure, Summary};
pub use timeseries::TimeseriesWriter;

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

/// The file in an output directory that lists, one name a line, every file the last run
/// wrote there. The next run into the same directory removes those files first, so no plot
/// or summary of an older run sits beside a new (possibly cut-off) one; files it did not
/// write are never touched.
pub const MANIFEST: &str = ".harness-files";

/// An output directory being written: each file is listed in [`MANIFEST`] before it is
/// created, so even a run that crashes leaves a complete list for the next one.
pub struct OutputDir {
    dir: PathBuf,
    manifest: File,
}

impl OutputDir {
    /// Create `dir` (and its parents) and remove the files the previous run there listed.
    pub fn prepare(dir: &Path) -> io::Result<OutputDir> {
        fs::create_dir_all(dir)?;
        let manifest_path = dir.join(MANIFEST);
        match fs::read_to_string(&manifest_path) {
            Ok(text) => {
                for name in text.lines().filter(|l| is_plain_name(l)) {
                    match fs::remove_file(dir.join(name)) {
                        Err(e) if e.kind() != io::ErrorKind::NotFound => {
                            return Err(io::Error::new(
                                e.kind(),
                                format!("cannot remove {name} of the previous run: {e}"),
                            ))
                        }
                        _ => {}
                    }
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        let manifest = OpenOptions::new()
            .create(true)
            .write(true)
            .truncate(true)
            .open(&manifest_path)?;
        Ok(OutputDir {
            dir: dir.to_path_buf(),
            manifest,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// List `path` (a file directly in the directory) as written by this run; call it
    /// before creating the file.
    pub fn claim(&mut self, path: &Path) -> io::Result<()> {
        let name = path
            .strip_prefix(&self.dir)
            .ok()
            .and_then(|p| p.to_str())
            .filter(|n| is_plain_name(n))
            .ok_or_else(|| {
                io::Error::other(format!(
                    "{} is not a file of {}",
                    path.display(),
                    self.dir.display()
                ))
            })?;
        writeln!(self.manifest, "{name}")?;
        self.manifest.flush()
    }
}

/// A file name directly inside the directory (no separator, not `.` or `..`, not the
/// manifest itself): only such names are ever removed.
fn is_plain_name(name: &str) -> bool {
    let mut parts = Path::new(name).components();
    matches!((parts.next(), parts.next()), (Some(Component::Normal(n)), None) if n != MANIFEST)
}
