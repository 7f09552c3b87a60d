//! The figures of one section as a table, printed aligned on a terminal or as Markdown.

use std::fmt::Write;

/// One section's figures: a title, column headings, rows of cells already formatted, and
/// notes (how it was measured, what a target says, why a section was skipped).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The section's title.
    pub title: String,
    /// The column headers.
    pub headers: Vec<String>,
    /// The rows, one cell per header.
    pub rows: Vec<Vec<String>>,
    /// Notes printed under the table (a skipped section says why here).
    pub notes: Vec<String>,
}

impl Table {
    /// An empty table with `title` and `headers`.
    pub fn new(title: &str, headers: &[&str]) -> Table {
        Table {
            title: title.to_owned(),
            headers: headers.iter().map(|h| (*h).to_owned()).collect(),
            rows: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Append a row (as many cells as headers).
    pub fn row(&mut self, cells: Vec<String>) {
        debug_assert_eq!(cells.len(), self.headers.len(), "{}", self.title);
        self.rows.push(cells);
    }

    /// Append a note printed under the table.
    pub fn note(&mut self, text: impl Into<String>) {
        self.notes.push(text.into());
    }

    /// Why the section was skipped (its `SKIPPED: ` note), if it was.
    pub fn skipped(&self) -> Option<&str> {
        self.notes.iter().find_map(|n| n.strip_prefix("SKIPPED: "))
    }

    /// Aligned plain text for a terminal.
    pub fn to_text(&self) -> String {
        let mut widths: Vec<usize> = self.headers.iter().map(|h| h.chars().count()).collect();
        for row in &self.rows {
            for (w, cell) in widths.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let line = |cells: &[String]| -> String {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect();
            padded.join("  ").trim_end().to_owned()
        };
        let mut out = String::new();
        let _ = writeln!(out, "== {}", self.title);
        if !self.rows.is_empty() {
            let _ = writeln!(out, "{}", line(&self.headers));
            let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
            let _ = writeln!(out, "{}", rule.join("  "));
            for row in &self.rows {
                let _ = writeln!(out, "{}", line(row));
            }
        }
        for note in &self.notes {
            let _ = writeln!(out, "  {note}");
        }
        out
    }

    /// A Markdown section: `### title`, a pipe table, the notes as a list.
    pub fn to_markdown(&self) -> String {
        let escape = |s: &str| s.replace('|', "\\|");
        let mut out = String::new();
        let _ = writeln!(out, "### {}\n", self.title);
        if !self.rows.is_empty() {
            let heads: Vec<String> = self.headers.iter().map(|h| escape(h)).collect();
            let _ = writeln!(out, "| {} |", heads.join(" | "));
            let _ = writeln!(out, "|{}|", vec!["---"; self.headers.len()].join("|"));
            for row in &self.rows {
                let cells: Vec<String> = row.iter().map(|c| escape(c)).collect();
                let _ = writeln!(out, "| {} |", cells.join(" | "));
            }
            out.push('\n');
        }
        for note in &self.notes {
            let _ = writeln!(out, "- {}", escape(note));
        }
        if !self.notes.is_empty() {
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_markdown() {
        let mut t = Table::new("Plant", &["case", "us"]);
        t.row(vec!["rapier".into(), "1.5 [1.4, 1.6]".into()]);
        t.row(vec!["a|b".into(), "2".into()]);
        t.note("median [min, max]");
        let text = t.to_text();
        assert!(text
            .starts_with("== Plant\ncase    us\n------  --------------\nrapier  1.5 [1.4, 1.6]\n"));
        assert!(text.ends_with("  median [min, max]\n"));
        let md = t.to_markdown();
        assert!(
            md.contains("| case | us |\n|---|---|\n| rapier | 1.5 [1.4, 1.6] |\n| a\\|b | 2 |\n")
        );
        assert!(md.contains("- median [min, max]\n"));
    }
}
