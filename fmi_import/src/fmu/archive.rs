//! Unpacking an FMU archive into a temporary directory, refusing entries that would land
//! outside it.

use std::fs::{self, File};
use std::io;
use std::path::{Component, Path, PathBuf};

use tempfile::TempDir;

use super::model_description::ModelDescriptionError;
use super::FmuError;

/// The largest `modelDescription.xml` read, bytes (40 MiB). fmpy gives up near 44 MB;
/// a description this large is a damaged or hostile archive, not a model, and refusing it
/// keeps `harness info` from reading a zip bomb into memory.
pub const MAX_MODEL_DESCRIPTION_BYTES: u64 = 40 << 20;

/// The default cap on everything one FMU unpacks to, bytes (1 GiB); see [`max_unpacked_bytes`].
pub const DEFAULT_MAX_UNPACKED_BYTES: u64 = 1 << 30;

/// The environment variable that overrides [`DEFAULT_MAX_UNPACKED_BYTES`]: a number of
/// bytes, optionally with a suffix K, M or G (powers of 1024), e.g. `4G`.
pub const MAX_UNPACKED_ENV: &str = "HARNESS_MAX_UNPACKED";

/// The cap on the unpacked size of one FMU: `$HARNESS_MAX_UNPACKED` when set, else 1 GiB.
/// Both the sizes the archive declares and the bytes it really inflates to count.
pub fn max_unpacked_bytes() -> Result<u64, BadSizeLimit> {
    match std::env::var(MAX_UNPACKED_ENV) {
        Err(_) => Ok(DEFAULT_MAX_UNPACKED_BYTES),
        Ok(text) => parse_size(&text).ok_or(BadSizeLimit { text }),
    }
}

/// `$HARNESS_MAX_UNPACKED` is not a size.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{MAX_UNPACKED_ENV}={text:?} is not a size (bytes, or a number with K, M or G)")]
pub struct BadSizeLimit {
    /// The variable's text.
    pub text: String,
}

fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let (digits, shift) = match t.char_indices().last()? {
        (i, 'K' | 'k') => (&t[..i], 10),
        (i, 'M' | 'm') => (&t[..i], 20),
        (i, 'G' | 'g') => (&t[..i], 30),
        _ => (t, 0),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

/// `n` bytes for a message.
fn size(n: u64) -> String {
    if n >= 1 << 20 {
        format!("{:.1} MiB", n as f64 / f64::from(1u32 << 20))
    } else {
        format!("{n} bytes")
    }
}

/// Whether an entry is one no importer reads: the FMU's `documentation/` and `sources/`
/// (FMI 2.0, 2.4; FMI 3.0, 2.5). They are checked like every entry, but not written.
fn left_packed(relative: &Path) -> bool {
    matches!(
        relative.components().next(),
        Some(Component::Normal(top)) if top == "documentation" || top == "sources"
    )
}

/// Unpack `path` into a new temporary directory (removed when the returned value drops),
/// except `documentation/` and `sources/`, which no importer reads (a packed FMU's licence
/// files are most of its entries).
///
/// Every entry name is checked before anything is written: absolute paths, `..` that leaves
/// the directory (zip-slip), backslashes, drive letters and symbolic links are refused.
pub fn unpack(path: &Path) -> Result<TempDir, FmuError> {
    let fail = |message: String| FmuError::Archive {
        path: path.to_owned(),
        message,
    };
    let mut zip = open_zip(path)?;

    let limit = max_unpacked_bytes().map_err(|e| fail(e.to_string()))?;
    let mut declared = 0u64;
    let mut entries = Vec::with_capacity(zip.len());
    for i in 0..zip.len() {
        let entry = zip
            .by_index_raw(i)
            .map_err(|e| fail(format!("entry {i} of the archive is unreadable: {e}")))?;
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let relative =
            checked_name(&name).map_err(|why| fail(format!("refusing entry {name:?}: {why}")))?;
        if entry.is_symlink() {
            return Err(fail(format!(
                "refusing entry {name:?}: symbolic links are not allowed"
            )));
        }
        declared = declared.saturating_add(entry.size());
        if relative == Path::new("modelDescription.xml")
            && entry.size() > MAX_MODEL_DESCRIPTION_BYTES
        {
            return Err(fail(format!(
                "modelDescription.xml declares {}, more than the {} a model description may have",
                size(entry.size()),
                size(MAX_MODEL_DESCRIPTION_BYTES)
            )));
        }
        entries.push((i, relative, entry.is_dir()));
    }
    if declared > limit {
        return Err(fail(format!(
            "the archive declares {} unpacked, more than the limit of {} (set {MAX_UNPACKED_ENV}, e.g. {MAX_UNPACKED_ENV}=4G, to allow more)",
            size(declared),
            size(limit)
        )));
    }
    if !entries
        .iter()
        .any(|(_, p, dir)| !dir && p == Path::new("modelDescription.xml"))
    {
        return Err(fail(
            "the archive has no modelDescription.xml at its top level".into(),
        ));
    }

    let dir = tempfile::Builder::new()
        .prefix("harness-fmu-")
        .tempdir()
        .map_err(|e| fail(format!("cannot make a temporary directory: {e}")))?;
    let mut remaining = limit;
    for (i, relative, is_dir) in entries {
        if left_packed(&relative) {
            continue;
        }
        let target = dir.path().join(&relative);
        let write = |e: io::Error| fail(format!("cannot unpack {}: {e}", relative.display()));
        if is_dir {
            fs::create_dir_all(&target).map_err(write)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(write)?;
        }
        let mut entry = zip
            .by_index(i)
            .map_err(|e| fail(format!("cannot read {}: {e}", relative.display())))?;
        let mut out = File::create(&target).map_err(write)?;
        // The declared sizes may lie: count what really comes out.
        let is_description = relative == Path::new("modelDescription.xml");
        let cap = if is_description {
            remaining.min(MAX_MODEL_DESCRIPTION_BYTES)
        } else {
            remaining
        };
        let copied = io::copy(&mut io::Read::take(&mut entry, cap + 1), &mut out).map_err(write)?;
        if is_description && copied > MAX_MODEL_DESCRIPTION_BYTES {
            return Err(fail(format!(
                "modelDescription.xml inflates beyond the {} a model description may have",
                size(MAX_MODEL_DESCRIPTION_BYTES)
            )));
        }
        if copied > remaining {
            return Err(fail(format!(
                "{} inflates beyond the limit of {} unpacked (its header declared {}); set {MAX_UNPACKED_ENV} to allow more",
                relative.display(),
                size(limit),
                size(entry.size())
            )));
        }
        remaining -= copied;
    }
    Ok(dir)
}

/// Read `modelDescription.xml` and list the platforms of `binaries/` without unpacking.
pub fn read_model_description(path: &Path) -> Result<(String, Vec<String>), FmuError> {
    let fail = |message: String| FmuError::Archive {
        path: path.to_owned(),
        message,
    };
    let mut zip = open_zip(path)?;
    let mut platforms: Vec<String> = zip
        .file_names()
        .filter_map(|n| {
            n.strip_prefix("binaries/")?
                .split_once('/')
                .map(|(p, _)| p.to_owned())
        })
        .filter(|p| !p.is_empty())
        .collect();
    platforms.sort();
    platforms.dedup();
    let mut entry = zip
        .by_name("modelDescription.xml")
        .map_err(|_| fail("the archive has no modelDescription.xml at its top level".into()))?;
    let md_error = |error: ModelDescriptionError| FmuError::ModelDescription {
        path: path.to_owned(),
        error: Box::new(error),
    };
    let too_large = |n: u64| {
        md_error(ModelDescriptionError::TooLarge {
            size: size(n),
            limit: size(MAX_MODEL_DESCRIPTION_BYTES),
        })
    };
    if entry.size() > MAX_MODEL_DESCRIPTION_BYTES {
        return Err(too_large(entry.size()));
    }
    let mut bytes = Vec::new();
    io::Read::read_to_end(
        &mut io::Read::take(&mut entry, MAX_MODEL_DESCRIPTION_BYTES + 1),
        &mut bytes,
    )
    .map_err(|e| md_error(ModelDescriptionError::ReadArchive(e.to_string())))?;
    if bytes.len() as u64 > MAX_MODEL_DESCRIPTION_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    let xml = super::model_description::decode(&bytes).map_err(md_error)?;
    Ok((xml, platforms))
}

/// Open `path` as a zip archive; the error says what the file is instead (missing, empty,
/// a truncated or damaged archive, not an archive at all).
fn open_zip(path: &Path) -> Result<zip::ZipArchive<File>, FmuError> {
    let fail = |message: String| FmuError::Archive {
        path: path.to_owned(),
        message,
    };
    let mut file = File::open(path).map_err(|e| fail(format!("cannot open the FMU: {e}")))?;
    let length = file
        .metadata()
        .map_err(|e| fail(format!("cannot open the FMU: {e}")))?
        .len();
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(fail(
            "it is a directory; give the .fmu file (a zip archive)".into(),
        ));
    }
    if length == 0 {
        return Err(fail("not an FMU: the file is empty (0 bytes)".into()));
    }
    let mut magic = [0u8; 4];
    let starts_like_zip =
        io::Read::read_exact(&mut file, &mut magic).is_ok() && magic == *b"PK\x03\x04";
    io::Seek::rewind(&mut file).map_err(|e| fail(format!("cannot read the FMU: {e}")))?;
    zip::ZipArchive::new(file).map_err(|e| {
        fail(if starts_like_zip {
            format!("the zip archive is truncated or damaged ({length} bytes; {e})")
        } else {
            format!("not an FMU: cannot read it as a zip archive ({e})")
        })
    })
}

/// The relative path an entry name stands for, or why it is refused.
fn checked_name(name: &str) -> Result<PathBuf, &'static str> {
    if name.is_empty() {
        return Err("the name is empty");
    }
    if name.contains('\\') {
        return Err("it contains a backslash (FMI wants forward slashes)");
    }
    if name.contains('\0') {
        return Err("it contains a NUL");
    }
    if name.starts_with('/') {
        return Err("it is an absolute path");
    }
    if name.contains(':') {
        return Err("it contains a drive or device letter (':')");
    }
    let mut depth = 0usize;
    let mut out = PathBuf::new();
    for component in Path::new(name).components() {
        match component {
            Component::Normal(part) => {
                depth += 1;
                out.push(part);
            }
            Component::CurDir => {}
            Component::ParentDir => {
                if depth == 0 {
                    return Err("it escapes the FMU's directory through '..' (zip-slip)");
                }
                depth -= 1;
                out.pop();
            }
            Component::RootDir | Component::Prefix(_) => return Err("it is an absolute path"),
        }
    }
    if out.as_os_str().is_empty() {
        return Err("it names the FMU's directory itself");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_take_binary_suffixes() {
        assert_eq!(parse_size("1024"), Some(1024));
        assert_eq!(parse_size("4G"), Some(4 << 30));
        assert_eq!(parse_size(" 10 m "), Some(10 << 20));
        assert_eq!(parse_size("2K"), Some(2048));
        assert_eq!(parse_size("G"), None);
        assert_eq!(parse_size("-1"), None);
        assert_eq!(parse_size("99999999999G"), None);
    }

    #[test]
    fn names_inside_the_directory_are_kept() {
        assert_eq!(
            checked_name("binaries/linux64/A.so"),
            Ok(PathBuf::from("binaries/linux64/A.so"))
        );
        assert_eq!(
            checked_name("./resources/x/../y.txt"),
            Ok(PathBuf::from("resources/y.txt"))
        );
        assert_eq!(checked_name("resources/"), Ok(PathBuf::from("resources")));
    }

    #[test]
    fn documentation_and_sources_stay_packed() {
        for name in ["documentation/index.html", "documentation", "sources/a.c"] {
            assert!(left_packed(&checked_name(name).unwrap()), "{name}");
        }
        for name in [
            "modelDescription.xml",
            "binaries/linux64/A.so",
            "resources/documentation/x",
            "documentation.txt",
        ] {
            assert!(!left_packed(&checked_name(name).unwrap()), "{name}");
        }
    }

    #[test]
    fn names_leaving_the_directory_are_refused() {
        for bad in [
            "../evil.so",
            "a/../../evil",
            "/etc/passwd",
            "C:/x",
            "a\\b",
            "",
            ".",
            "a/..",
        ] {
            assert!(checked_name(bad).is_err(), "{bad:?} accepted");
        }
    }
}
