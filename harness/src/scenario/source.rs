//! Where a key sits in a scenario file: byte spans to dotted key paths and line numbers, and
//! back. Every scenario error names the file, the line and the key through this map.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde_spanned::Spanned;
use toml::de::{DeTable, DeValue};

/// An error in a scenario file: which file, where, which key, what is wrong. Shown as
/// `file:line:column: key `path`: message`, the parts not known left out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{}{}: {}{message}",
    .file.display(),
    place(*.line, *.column),
    key_prefix(.key.as_deref())
)]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// 1-based line and column of the offending key or value, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// Dotted key path (`rates.control_hz`, `vehicles.initial[2].x`), when known.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// `:line` or `:line:column` after the file name, when known.
fn place(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(line), Some(column)) => format!(":{line}:{column}"),
        (Some(line), None) => format!(":{line}"),
        (None, _) => String::new(),
    }
}

/// `key `path`: ` before the message, when the key is known.
fn key_prefix(key: Option<&str>) -> String {
    key.map(|key| format!("key `{key}`: ")).unwrap_or_default()
}

/// A scenario file's text, parsed again for spans when an error needs its line and key.
pub struct SourceMap {
    file: PathBuf,
    text: String,
}

impl SourceMap {
    /// Check `text` (the contents of `file`) for TOML syntax; a syntax error is returned as a
    /// [`ScenarioError`] with its line.
    pub fn parse(file: &Path, text: &str) -> Result<Self, ScenarioError> {
        DeTable::parse(text).map_err(|e| ScenarioError {
            file: file.to_path_buf(),
            line: e.span().map(|s| line_col(text, s.start).0),
            column: e.span().map(|s| line_col(text, s.start).1),
            key: None,
            message: format!("TOML syntax error: {}", e.message().trim()),
        })?;
        Ok(Self {
            file: file.to_path_buf(),
            text: text.to_owned(),
        })
    }

    fn table(&self) -> Option<Spanned<DeTable<'_>>> {
        DeTable::parse(&self.text).ok()
    }

    /// The file the text came from.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The error for a serde deserialization failure: its span names the key, or, for a
    /// missing field, the table that lacks it (none at the top level).
    pub fn deserialize_error(&self, error: &toml::de::Error) -> ScenarioError {
        let span = error.span();
        let key = match &span {
            Some(s) if error.message().starts_with("missing field") => self.table_spanning(s),
            Some(s) => self.key_at(s.start),
            None => None,
        };
        let (line, column) = match &span {
            Some(s) => {
                let (l, c) = line_col(&self.text, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        ScenarioError {
            file: self.file.clone(),
            line,
            column,
            key,
            message: error.message().trim().to_owned(),
        }
    }

    /// An error about the key at dotted `path`: the line is that of the key (or of its
    /// nearest existing parent when the key is absent).
    pub fn error_at(&self, path: &str, message: impl Into<String>) -> ScenarioError {
        let span = self.span_of(path);
        let (line, column) = match span {
            Some(s) => {
                let (l, c) = line_col(&self.text, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        ScenarioError {
            file: self.file.clone(),
            line,
            column,
            key: Some(path.to_owned()),
            message: message.into(),
        }
    }

    /// The span of the key at dotted `path` (`a.b[2].c`), or of its nearest existing parent.
    pub fn span_of(&self, path: &str) -> Option<Range<usize>> {
        let root = self.table()?;
        let mut best: Option<Range<usize>> = None;
        let mut value: Option<&DeValue<'_>> = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        for segment in split_path(path) {
            match segment {
                Segment::Key(name) => {
                    let t = match (table, value) {
                        (Some(t), _) => t,
                        (None, Some(DeValue::Table(t))) => t,
                        _ => return best,
                    };
                    let Some((k, v)) = t.get_key_value(name) else {
                        return best;
                    };
                    best = Some(k.span());
                    value = Some(v.get_ref());
                    table = None;
                }
                Segment::Index(i) => {
                    let Some(DeValue::Array(a)) = value else {
                        return best;
                    };
                    let Some(item) = a.get(i) else {
                        return best;
                    };
                    best = Some(item.span());
                    value = Some(item.get_ref());
                    table = None;
                }
            }
        }
        best
    }

    /// The dotted path of the table whose value spans exactly `span` (None for the document
    /// itself, or when no table does).
    fn table_spanning(&self, span: &Range<usize>) -> Option<String> {
        let root = self.table()?;
        let mut path = String::new();
        find_table(root.get_ref(), span, &mut path).then_some(path)
    }

    /// The dotted path of the innermost key whose key or value contains byte `offset`.
    pub fn key_at(&self, offset: usize) -> Option<String> {
        let root = self.table()?;
        let mut path = String::new();
        descend_table(root.get_ref(), offset, &mut path).then_some(path)
    }
}

/// Search the whole tree: a key whose own span holds the offset, or a scalar whose value
/// does. Tables made by `[header]`s do not span their keys, so every table is searched.
fn descend_table(table: &DeTable<'_>, offset: usize, path: &mut String) -> bool {
    for (k, v) in table.iter() {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(k.get_ref());
        if contains(&k.span(), offset) || descend_value(v, offset, path) {
            return true;
        }
        path.truncate(len);
    }
    false
}

fn descend_value(value: &Spanned<DeValue<'_>>, offset: usize, path: &mut String) -> bool {
    match value.get_ref() {
        DeValue::Table(t) => descend_table(t, offset, path),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                if descend_value(item, offset, path) {
                    return true;
                }
                path.truncate(len);
            }
            false
        }
        _ => contains(&value.span(), offset),
    }
}

/// Search the tree for a table (a key's value or an array item) spanning exactly `span`.
fn find_table(table: &DeTable<'_>, span: &Range<usize>, path: &mut String) -> bool {
    table.iter().any(|(k, v)| {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(k.get_ref());
        let found = find_in_value(v, span, path);
        if !found {
            path.truncate(len);
        }
        found
    })
}

fn find_in_value(value: &Spanned<DeValue<'_>>, span: &Range<usize>, path: &mut String) -> bool {
    match value.get_ref() {
        DeValue::Table(t) => value.span() == *span || find_table(t, span, path),
        DeValue::Array(a) => a.iter().enumerate().any(|(i, item)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let found = find_in_value(item, span, path);
            if !found {
                path.truncate(len);
            }
            found
        }),
        _ => false,
    }
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn split_path(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            out.push(Segment::Key(name));
        }
        for index in rest.split('[').filter(|s| !s.is_empty()) {
            if let Ok(i) = index.trim_end_matches(']').parse() {
                out.push(Segment::Index(i));
            }
        }
    }
    out
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}
