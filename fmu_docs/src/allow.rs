//! The licence allow-list of `deny.toml` (the `[licenses] allow` array of cargo-deny's format),
//! checked against every package in the workspace's dependency graph.
//!
//! Each crate's `license` field is parsed as an SPDX expression (cargo's `/` accepted for
//! `OR`, as crates.io does) and must be satisfiable by the allowed licences alone:
//! `MIT OR GPL-3.0` passes with MIT allowed, `MIT AND GPL-3.0` does not. A crate with no
//! `license` field (only `license-file`) cannot be judged and is refused, naming it.

use serde::Deserialize;
use std::path::Path;

/// A crate whose licence the allow-list does not cover.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refused {
    /// Crate name.
    pub name: String,
    /// Crate version.
    pub version: String,
    /// Its `license` field, or what stands in for it.
    pub license: String,
    /// Why it is refused.
    pub reason: Refusal,
}

/// Why a licence expression is not covered by the allow-list.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// The expression does not parse (spdx's message).
    #[error("not an SPDX expression: {0}")]
    NotSpdx(String),
    /// No choice within it is allowed.
    #[error("no licence in it is on the allow-list of deny.toml")]
    NotAllowed,
    /// The crate has no `license` field to judge.
    #[error("declares no SPDX `license` (only a licence file, or nothing)")]
    NoLicense,
}

/// A `deny.toml` whose allow-list cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum AllowListError {
    /// The file cannot be read.
    #[error("{}: {error}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not TOML of cargo-deny's shape.
    #[error("{}: {error}", path.display())]
    Toml {
        /// The file.
        path: std::path::PathBuf,
        /// The parser's error.
        error: toml::de::Error,
    },
    /// An entry of `[licenses] allow` is not an SPDX licence.
    #[error("{}: [licenses] allow: `{entry}` is not an SPDX licence: {error}", path.display())]
    NotSpdx {
        /// The file.
        path: std::path::PathBuf,
        /// The entry.
        entry: String,
        /// spdx's message.
        error: String,
    },
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} ({}): {}",
            self.name, self.version, self.license, self.reason
        )
    }
}

#[derive(Deserialize)]
struct DenyToml {
    licenses: Licenses,
}

#[derive(Deserialize)]
struct Licenses {
    allow: Vec<String>,
}

/// The allowed licences of `deny.toml`, each checked to be a known SPDX identifier (or
/// `ID WITH EXCEPTION`).
///
/// # Errors
/// The file cannot be read or parsed, or an entry is no SPDX licence; the message names the
/// file and the entry.
pub fn read_allow_list(path: &Path) -> Result<Vec<spdx::Licensee>, AllowListError> {
    let text = std::fs::read_to_string(path).map_err(|error| AllowListError::Read {
        path: path.to_owned(),
        error,
    })?;
    let parsed: DenyToml = toml::from_str(&text).map_err(|error| AllowListError::Toml {
        path: path.to_owned(),
        error,
    })?;
    parsed
        .licenses
        .allow
        .iter()
        .map(|entry| {
            spdx::Licensee::parse(entry).map_err(|e| AllowListError::NotSpdx {
                path: path.to_owned(),
                entry: entry.clone(),
                error: e.to_string(),
            })
        })
        .collect()
}

/// Whether the licence expression `license` is satisfied by `allowed`; `Err` says why not.
///
/// # Errors
/// The expression does not parse, or no choice within it is allowed.
pub fn judge(license: &str, allowed: &[spdx::Licensee]) -> Result<(), Refusal> {
    let expression = spdx::Expression::parse_mode(license, spdx::ParseMode::LAX)
        .map_err(|e| Refusal::NotSpdx(e.to_string()))?;
    if expression.evaluate(|req| allowed.iter().any(|a| a.satisfies(req))) {
        Ok(())
    } else {
        Err(Refusal::NotAllowed)
    }
}

/// Every package of `metadata` whose licence `allowed` does not cover.
#[must_use]
pub fn refused(metadata: &cargo_metadata::Metadata, allowed: &[spdx::Licensee]) -> Vec<Refused> {
    let mut out = Vec::new();
    for p in &metadata.packages {
        let verdict = match &p.license {
            Some(license) => judge(license, allowed),
            None => Err(Refusal::NoLicense),
        };
        if let Err(reason) = verdict {
            out.push(Refused {
                name: p.name.to_string(),
                version: p.version.to_string(),
                license: p.license.clone().unwrap_or_else(|| "none".into()),
                reason,
            });
        }
    }
    out.sort_by(|a, b| (&a.name, &a.version).cmp(&(&b.name, &b.version)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn allowed() -> Vec<spdx::Licensee> {
        ["MIT", "Apache-2.0", "Zlib"]
            .iter()
            .map(|l| spdx::Licensee::parse(l).unwrap())
            .collect()
    }

    #[test]
    fn or_needs_one_and_needs_all() {
        let a = allowed();
        assert!(judge("MIT OR Apache-2.0", &a).is_ok());
        assert!(judge("MIT/Apache-2.0", &a).is_ok());
        assert!(judge("GPL-3.0-only OR MIT", &a).is_ok());
        assert!(judge("(MIT OR Apache-2.0) AND Zlib", &a).is_ok());
        assert!(judge("MIT AND GPL-3.0-only", &a).is_err());
        assert!(judge("GPL-3.0-only", &a).is_err());
        assert!(judge("LGPL-2.1-or-later", &a).is_err());
        assert!(judge("not a licence ((", &a).is_err());
    }
}
