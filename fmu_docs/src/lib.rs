//! The `documentation/` folder of every FMU we pack.
//!
//! An FMU carries a compiled copy of every crate its library links, and the MIT and
//! Apache-2.0 licences (and the others in our dependency graph) require their text to travel
//! with such a copy. FMI 2.0.4 and 3.0 recommend `documentation/licenses/` inside the archive
//! for exactly this, and `documentation/index.html` as the entry page. This crate computes
//! which crates are compiled into a package's library and collects their licence files:
//!
//! - [`crates_in_binary`]: the crates the library of a workspace package links, as `cargo tree`
//!   resolves them for that package alone (normal dependencies for the host, proc-macro
//!   crates and their dependencies left out: they run in the compiler and leave no code in
//!   the binary), each with the licence files its published package ships. A crate that
//!   ships no licence text is an error naming it, so a new dependency cannot slip into an
//!   FMU without its licence.
//! - [`documentation_entries`]: the archive entries `documentation/index.html`,
//!   `documentation/licenses/README.txt` (one line per crate), our own licence texts, the Rust
//!   standard library's copyright notice (it is linked in as well) and
//!   `documentation/licenses/<crate>-<version>/<file>` for every dependency.
//!
//! - [`allow`]: the licence allow-list of `deny.toml`, checked against every package of the
//!   workspace's graph (a test runs it, so a dependency with a licence we cannot ship fails
//!   the build with its name).
//!
//! Nothing here is kept by hand: the list follows the dependency graph at pack time.

#![warn(missing_docs)]

pub mod allow;
mod archive;

pub use archive::document_fmu;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What can go wrong while collecting the licences.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `cargo tree` or `cargo metadata` could not be run or failed.
    #[error("{command}: {message}")]
    Cargo {
        /// The command that failed.
        command: String,
        /// Its error output or the reason it could not start.
        message: String,
    },
    /// `cargo tree` named a crate that `cargo metadata` does not know.
    #[error("crate {name} {version} is in `cargo tree` but not in `cargo metadata`")]
    UnknownCrate {
        /// Crate name.
        name: String,
        /// Crate version.
        version: String,
    },
    /// A crate compiled into the binary ships no licence text.
    #[error(
        "crate {name} {version} ({license}) ships no licence file (LICENSE*, COPYING*, ...) \
         in {dir}: its licence text cannot be put into the FMU"
    )]
    NoLicenceText {
        /// Crate name.
        name: String,
        /// Crate version.
        version: String,
        /// Its declared licence expression.
        license: String,
        /// Where its sources are.
        dir: String,
    },
    /// A licence file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// One licence file of a crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LicenceFile {
    /// File name as the crate ships it (`LICENSE-MIT`, `COPYING`, ...).
    pub name: String,
    /// Its bytes.
    pub text: Vec<u8>,
}

/// A crate compiled into the binary, with its licence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CrateLicence {
    /// Crate name.
    pub name: String,
    /// Crate version.
    pub version: String,
    /// The SPDX expression of its `license` field (or `license-file`).
    pub license: String,
    /// Its repository, where the crate declares one.
    pub repository: Option<String>,
    /// True for the crates of this workspace (covered by our own licence files).
    pub ours: bool,
    /// The licence files it ships (empty for ours).
    pub files: Vec<LicenceFile>,
}

impl CrateLicence {
    /// The folder of its files under `documentation/licenses/`.
    #[must_use]
    pub fn folder(&self) -> String {
        format!("{}-{}", self.name, self.version)
    }
}

/// What the index page says about the model.
#[derive(Clone, Debug)]
pub struct ModelInfo<'a> {
    /// `modelName`.
    pub model_name: &'a str,
    /// `modelIdentifier`.
    pub model_identifier: &'a str,
    /// One line of description.
    pub description: &'a str,
    /// `fmiVersion` ("2.0", "3.0").
    pub fmi_version: &'a str,
    /// The model's version (the crate version).
    pub version: &'a str,
    /// The GUID (FMI 2.0) or instantiation token (FMI 3.0).
    pub guid: &'a str,
    /// The workspace package whose library the FMU carries.
    pub package: &'a str,
}

/// The file names a crate's licence text goes by.
fn is_licence_file(name: &str) -> bool {
    let upper = name.to_ascii_uppercase();
    [
        "LICENSE",
        "LICENCE",
        "COPYING",
        "UNLICENSE",
        "NOTICE",
        "COPYRIGHT",
    ]
    .iter()
    .any(|p| upper.starts_with(p))
}

fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// `(name, version)` of every crate `cargo tree` lists for the library of `package`: normal
/// dependencies for the host platform, without proc-macro crates and what only they use.
fn tree(workspace: &Path, package: &str) -> Result<BTreeSet<(String, String)>, Error> {
    let args = [
        "tree",
        "-p",
        package,
        "-e",
        "normal,no-proc-macro",
        "--prefix",
        "none",
        "--format",
        "{p}",
    ];
    let command = format!("cargo {}", args.join(" "));
    let out = Command::new(cargo())
        .current_dir(workspace)
        .args(args)
        .output()
        .map_err(|e| Error::Cargo {
            command: command.clone(),
            message: e.to_string(),
        })?;
    if !out.status.success() {
        return Err(Error::Cargo {
            command,
            message: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(parse_tree(&String::from_utf8_lossy(&out.stdout)))
}

/// Lines `name vVERSION [(path)] [(*)]` into `(name, version)` pairs.
fn parse_tree(text: &str) -> BTreeSet<(String, String)> {
    text.lines()
        .filter_map(|line| {
            let mut words = line.split_whitespace();
            let name = words.next()?;
            let version = words.next()?.strip_prefix('v')?;
            Some((name.to_string(), version.to_string()))
        })
        .collect()
}

/// The crates compiled into the library of workspace package `package`, with their licence
/// files, sorted by name and version.
///
/// # Errors
/// When cargo cannot be run, or a dependency ships no licence file ([`Error::NoLicenceText`]).
pub fn crates_in_binary(workspace: &Path, package: &str) -> Result<Vec<CrateLicence>, Error> {
    let wanted = tree(workspace, package)?;
    let metadata = cargo_metadata::MetadataCommand::new()
        .cargo_path(PathBuf::from(cargo()))
        .current_dir(workspace)
        .exec()
        .map_err(|e| Error::Cargo {
            command: "cargo metadata".into(),
            message: e.to_string(),
        })?;
    let members: BTreeSet<_> = metadata.workspace_members.iter().collect();
    let mut crates = Vec::with_capacity(wanted.len());
    for (name, version) in &wanted {
        let package = metadata
            .packages
            .iter()
            .find(|p| p.name.as_str() == name && p.version.to_string() == *version)
            .ok_or_else(|| Error::UnknownCrate {
                name: name.clone(),
                version: version.clone(),
            })?;
        let ours = members.contains(&package.id);
        let license = package
            .license
            .clone()
            .or_else(|| package.license_file.as_ref().map(|f| format!("see {f}")))
            .unwrap_or_else(|| "no licence declared".into());
        let files = if ours {
            Vec::new()
        } else {
            licence_files(package, name, version, &license)?
        };
        crates.push(CrateLicence {
            name: name.clone(),
            version: version.clone(),
            license,
            repository: package.repository.clone(),
            ours,
            files,
        });
    }
    Ok(crates)
}

fn read(path: &Path) -> Result<Vec<u8>, Error> {
    std::fs::read(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

fn licence_files(
    package: &cargo_metadata::Package,
    name: &str,
    version: &str,
    license: &str,
) -> Result<Vec<LicenceFile>, Error> {
    let dir = package
        .manifest_path
        .parent()
        .map(|d| d.as_std_path().to_path_buf())
        .unwrap_or_default();
    let mut paths = BTreeSet::new();
    if let Some(file) = &package.license_file {
        paths.insert(dir.join(file.as_std_path()));
    }
    let entries = std::fs::read_dir(&dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if is_licence_file(&file_name) && entry.path().is_file() {
            paths.insert(entry.path());
        }
    }
    if paths.is_empty() {
        // Some crates (rapier's, parry's) publish no licence file: ship the standard text of
        // each licence their expression names, with the holders their manifest gives.
        let standard = standard_texts(package, license);
        if standard.is_empty() {
            return Err(Error::NoLicenceText {
                name: name.into(),
                version: version.into(),
                license: license.into(),
                dir: dir.display().to_string(),
            });
        }
        return Ok(standard);
    }
    paths
        .into_iter()
        .map(|path| {
            Ok(LicenceFile {
                name: path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                text: read(&path)?,
            })
        })
        .collect()
}

/// The standard licence texts this crate ships (`fmu_docs/licenses/<SPDX id>.txt`).
const STANDARD_TEXTS: [(&str, &str); 2] = [
    ("MIT", include_str!("../licenses/MIT.txt")),
    ("Apache-2.0", include_str!("../licenses/Apache-2.0.txt")),
];

/// For a crate that ships no licence file: the standard text of every licence its expression
/// `license` names that we have, each headed by what the crate declares and who holds it.
fn standard_texts(package: &cargo_metadata::Package, license: &str) -> Vec<LicenceFile> {
    let ids: BTreeSet<&str> = license
        .split(|c: char| c.is_whitespace() || "()/".contains(c))
        .filter(|w| !w.is_empty() && !["OR", "AND", "WITH"].contains(w))
        .collect();
    let holders = if package.authors.is_empty() {
        format!("the {} developers", package.name)
    } else {
        package.authors.join(", ")
    };
    STANDARD_TEXTS
        .iter()
        .filter(|(id, _)| ids.contains(id))
        .map(|(id, text)| LicenceFile {
            name: format!("{id}.txt"),
            text: format!(
                "{} {} is licensed under {license} and publishes no licence file with its \
                 sources; below is the standard text of {id}.\nCopyright holders, as its \
                 Cargo.toml names them: {holders}.\n\n{text}",
                package.name, package.version
            )
            .into_bytes(),
        })
        .collect()
}

/// The Rust standard library's copyright notice from the toolchain that builds the FMU, where
/// the toolchain ships it (`<sysroot>/share/doc/rust/COPYRIGHT-library.html`).
fn rust_std_notice() -> Option<Vec<u8>> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let out = Command::new(rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()?;
    let sysroot = String::from_utf8(out.stdout).ok()?;
    let doc = Path::new(sysroot.trim()).join("share/doc/rust");
    ["COPYRIGHT-library.html", "COPYRIGHT.html", "COPYRIGHT"]
        .iter()
        .find_map(|f| std::fs::read(doc.join(f)).ok())
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Our own licence files at the workspace root.
pub const OWN_LICENCES: [&str; 2] = ["LICENSE-MIT", "LICENSE-APACHE"];

/// The `documentation/` entries of the FMU: `(path in the archive, bytes)`, in a fixed order
/// so that the same inputs give the same archive.
///
/// # Errors
/// When our own licence files cannot be read from `workspace`.
pub fn documentation_entries(
    workspace: &Path,
    model: &ModelInfo<'_>,
    crates: &[CrateLicence],
) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let mut entries = Vec::new();
    for own in OWN_LICENCES {
        entries.push((
            format!("documentation/licenses/{own}"),
            read(&workspace.join(own))?,
        ));
    }
    let std_notice = rust_std_notice();
    if let Some(notice) = &std_notice {
        entries.push((
            "documentation/licenses/rust-std/COPYRIGHT-library.html".into(),
            notice.clone(),
        ));
    }
    let mut listing = format!(
        "Licences of the software compiled into {}.fmu ({}, version {}).\n\n\
         The model itself ({} and the other crates of its workspace) is licensed under\n\
         MIT OR Apache-2.0: LICENSE-MIT, LICENSE-APACHE.\n",
        model.model_identifier, model.model_name, model.version, model.package
    );
    if std_notice.is_some() {
        listing
            .push_str("The Rust standard library is linked in: rust-std/COPYRIGHT-library.html.\n");
    }
    listing.push_str("\nEvery other crate, its licence expression and its files:\n\n");
    for c in crates.iter().filter(|c| !c.ours) {
        let names: Vec<_> = c.files.iter().map(|f| f.name.as_str()).collect();
        listing.push_str(&format!(
            "{} {}  [{}]  {}/: {}\n",
            c.name,
            c.version,
            c.license,
            c.folder(),
            names.join(", ")
        ));
        for f in &c.files {
            entries.push((
                format!("documentation/licenses/{}/{}", c.folder(), f.name),
                f.text.clone(),
            ));
        }
    }
    entries.push((
        "documentation/licenses/README.txt".into(),
        listing.into_bytes(),
    ));
    entries.push((
        "documentation/index.html".into(),
        index_html(model, crates).into_bytes(),
    ));
    Ok(entries)
}

fn index_html(model: &ModelInfo<'_>, crates: &[CrateLicence]) -> String {
    let rows: String = crates
        .iter()
        .filter(|c| !c.ours)
        .map(|c| {
            format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td><a href=\"licenses/{}/\">{}</a></td></tr>\n",
                escape_html(&c.name),
                escape_html(&c.version),
                escape_html(&c.license),
                escape_html(&c.folder()),
                c.files
                    .iter()
                    .map(|f| escape_html(&f.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{name}</title></head><body>\n\
         <h1>{name}</h1>\n<p>{description}</p>\n<table>\n\
         <tr><th>model identifier</th><td>{id}</td></tr>\n\
         <tr><th>FMI version</th><td>{fmi}</td></tr>\n\
         <tr><th>version</th><td>{version}</td></tr>\n\
         <tr><th>GUID</th><td>{guid}</td></tr>\n\
         <tr><th>source</th><td>the formation-cosim workspace, crate <code>{package}</code> \
         (its README documents the variables; licensed MIT OR Apache-2.0)</td></tr>\n\
         </table>\n<h2>Licences</h2>\n\
         <p>The library in <code>binaries/</code> contains the crates below and the Rust \
         standard library. Their licence texts are in <a href=\"licenses/\">licenses/</a>; \
         <a href=\"licenses/README.txt\">licenses/README.txt</a> lists them.</p>\n\
         <table>\n<tr><th>crate</th><th>version</th><th>licence</th><th>files</th></tr>\n\
         {rows}</table>\n</body></html>\n",
        name = escape_html(model.model_name),
        description = escape_html(model.description),
        id = escape_html(model.model_identifier),
        fmi = escape_html(model.fmi_version),
        version = escape_html(model.version),
        guid = escape_html(model.guid),
        package = escape_html(model.package),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_lines_parse_with_paths_and_repeats() {
        let set = parse_tree(
            "controller_fmu v0.1.0 (/w/controller_fmu)\nzip v2.6.1\nzip v2.6.1 (*)\n\nnalgebra v0.34.2\n",
        );
        let names: Vec<_> = set.iter().map(|(n, v)| format!("{n}@{v}")).collect();
        assert_eq!(
            names,
            ["controller_fmu@0.1.0", "nalgebra@0.34.2", "zip@2.6.1"]
        );
    }

    #[test]
    fn licence_file_names() {
        for yes in [
            "LICENSE",
            "LICENSE-MIT",
            "license.txt",
            "COPYING",
            "UNLICENSE",
            "LICENCE.md",
        ] {
            assert!(is_licence_file(yes), "{yes}");
        }
        for no in ["README.md", "Cargo.toml", "src"] {
            assert!(!is_licence_file(no), "{no}");
        }
    }
}
