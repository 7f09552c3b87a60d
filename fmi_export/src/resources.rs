//! The FMU's `resources/` directory as the importer names it (`fmuResourceLocation`), and the
//! small `key = value` files a model keeps there (`resources/config.txt`).
use crate::error::{Error, Result};
use std::path::PathBuf;

/// The directory named by a `fmuResourceLocation` URI: `file:///abs/dir`, `file:/abs/dir`
/// or `file://localhost/abs/dir`, with or without a trailing slash, percent-encoded.
pub fn resource_dir(uri: &str) -> Result<PathBuf> {
    let rest = if let Some(rest) = uri.strip_prefix("file://localhost/") {
        format!("/{rest}")
    } else if let Some(rest) = uri.strip_prefix("file:///") {
        format!("/{rest}")
    } else if let Some(rest) = uri.strip_prefix("file:/") {
        if rest.starts_with('/') {
            return Err(Error::ForeignHost(uri.to_string()));
        }
        format!("/{rest}")
    } else {
        return Err(Error::NotFileUri(uri.to_string()));
    };
    Ok(PathBuf::from(percent_decode(&rest).map_err(|e| {
        Error::ResourceLocation {
            uri: uri.to_string(),
            reason: Box::new(e),
        }
    })?))
}

fn percent_decode(text: &str) -> Result<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or(Error::PercentEscape(i))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| Error::DecodedNotUtf8)
}

/// The `key = value` lines of `text` (`#` starts a comment, blank lines are skipped), with
/// their 1-based line numbers; `origin` names the text in the error for a line that is not
/// `key = value`.
pub fn key_values<'a>(text: &'a str, origin: &str) -> Result<Vec<(usize, &'a str, &'a str)>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            return Err(Error::KeyValueLine {
                origin: origin.to_string(),
                line: line_no,
                text: line.to_string(),
            });
        };
        out.push((line_no, key.trim(), value.trim()));
    }
    Ok(out)
}

/// Why a `config.txt` that holds one `max_vehicles = N` line gives no group size (the
/// controller's and the fleet's FMUs keep their size so). The messages name the file and line.
#[derive(Debug, thiserror::Error)]
pub enum MaxVehiclesError {
    /// A line that is not `key = value`.
    #[error("{0}")]
    Syntax(Error),
    /// `max_vehicles` is not a whole number.
    #[error("{origin}:{line}: max_vehicles = `{value}` is not a whole number")]
    NotWhole {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The value given.
        value: String,
    },
    /// `max_vehicles` outside `1..=max`.
    #[error("{origin}:{line}: max_vehicles = {value} is out of range 1..={max}")]
    OutOfRange {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The value given.
        value: usize,
        /// The largest size the binary serves.
        max: usize,
    },
    /// A key other than `max_vehicles`.
    #[error("{origin}:{line}: unknown key `{key}`")]
    UnknownKey {
        /// The file.
        origin: String,
        /// The line, from 1.
        line: usize,
        /// The key.
        key: String,
    },
    /// No `max_vehicles` line.
    #[error("{origin}: no max_vehicles line")]
    Missing {
        /// The file.
        origin: String,
    },
}

/// The group size in `text` (read from `origin`): `key = value` lines, `#` comments, one
/// `max_vehicles` between 1 and `max`, no other key.
pub fn parse_max_vehicles(
    text: &str,
    origin: &str,
    max: usize,
) -> std::result::Result<usize, MaxVehiclesError> {
    let mut max_vehicles = None;
    for (line, key, value) in key_values(text, origin).map_err(MaxVehiclesError::Syntax)? {
        if key != "max_vehicles" {
            return Err(MaxVehiclesError::UnknownKey {
                origin: origin.to_owned(),
                line,
                key: key.to_owned(),
            });
        }
        let n: usize = value.parse().map_err(|_| MaxVehiclesError::NotWhole {
            origin: origin.to_owned(),
            line,
            value: value.to_owned(),
        })?;
        if !(1..=max).contains(&n) {
            return Err(MaxVehiclesError::OutOfRange {
                origin: origin.to_owned(),
                line,
                value: n,
                max,
            });
        }
        max_vehicles = Some(n);
    }
    max_vehicles.ok_or_else(|| MaxVehiclesError::Missing {
        origin: origin.to_owned(),
    })
}

/// The text of the file at `path`; `None` when there is none.
pub fn read_if_present(path: &std::path::Path) -> std::io::Result<Option<String>> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn resource_uris_of_every_form() {
        for uri in [
            "file:///tmp/x%20y/resources",
            "file:///tmp/x%20y/resources/",
            "file:/tmp/x%20y/resources",
            "file://localhost/tmp/x%20y/resources/",
        ] {
            let dir = resource_dir(uri).unwrap();
            assert_eq!(dir.join("c.txt"), Path::new("/tmp/x y/resources/c.txt"));
        }
        assert!(resource_dir("http://example.com/r").is_err());
        assert!(resource_dir("file://otherhost/r").is_err());
        assert!(resource_dir("file:///bad%zzescape").is_err());
    }

    #[test]
    fn key_value_lines() {
        let kv = key_values("# c\n\na = 1 # one\nb=two\n", "f").unwrap();
        assert_eq!(kv, vec![(3, "a", "1"), (4, "b", "two")]);
        let e = key_values("oops\n", "f").unwrap_err();
        let e = e.to_string();
        assert!(e.contains("f:1") && e.contains("oops"), "{e}");
    }

    #[test]
    fn max_vehicles_and_its_errors() {
        let n = parse_max_vehicles("# size\nmax_vehicles = 32 # with slots\n", "c", 64).unwrap();
        assert_eq!(n, 32);
        let text = |r: std::result::Result<usize, MaxVehiclesError>| r.unwrap_err().to_string();
        assert_eq!(
            text(parse_max_vehicles("max_vehicles = many\n", "cfg", 64)),
            "cfg:1: max_vehicles = `many` is not a whole number"
        );
        assert_eq!(
            text(parse_max_vehicles("# c\nmax_vehicle = 3\n", "cfg", 64)),
            "cfg:2: unknown key `max_vehicle`"
        );
        assert_eq!(
            text(parse_max_vehicles("max_vehicles = 0", "cfg", 64)),
            "cfg:1: max_vehicles = 0 is out of range 1..=64"
        );
        assert_eq!(
            text(parse_max_vehicles("max_vehicles = 65", "cfg", 64)),
            "cfg:1: max_vehicles = 65 is out of range 1..=64"
        );
        assert_eq!(
            text(parse_max_vehicles("", "cfg", 64)),
            "cfg: no max_vehicles line"
        );
        assert!(text(parse_max_vehicles("oops", "cfg", 64)).contains("cfg:1"));
        let dir = tempfile_dir();
        assert_eq!(read_if_present(&dir.join("none.txt")).unwrap(), None);
        std::fs::write(dir.join("c.txt"), "x").unwrap();
        assert_eq!(
            read_if_present(&dir.join("c.txt")).unwrap().as_deref(),
            Some("x")
        );
        assert!(read_if_present(&dir).is_err(), "a directory cannot be read");
        std::fs::remove_dir_all(dir).unwrap();
    }

    fn tempfile_dir() -> PathBuf {
        let dir = std::env::temp_dir().join(format!("fmi_export-resources-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }
}
