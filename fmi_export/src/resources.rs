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
}
