//! The `[thesis]` table of a scenario: every shipped `fig*` scenario names its figure (the
//! number in its file name), the claim and its notes; mistakes in the table name their key.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::path::Path;

use harness::scenario::{Scenario, ScenarioError};

use support::workspace;

const MINIMAL: &str = r#"
name = "t"
plant = "particle"
duration = 1.0
[particle]
order = 2
[vehicles]
count = 2
initial = [{ x = 0.0, y = 0.0, course = 0.0 }, { x = 1.0, y = 0.0, course = 1.0 }]
[controller]
backend = "native"
"#;

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_str(text, Path::new("scn/thesis.toml"))
}

#[test]
fn a_scenario_without_the_table_has_no_figure() {
    assert_eq!(load(MINIMAL).unwrap().thesis, None);
}

#[test]
fn the_table_is_read_and_trimmed() {
    let text =
        format!("{MINIMAL}[thesis]\nfigure = \" 4.2 \"\nclaim = \"Section 4.3.1: they align.\"\n");
    let t = load(&text).unwrap().thesis.unwrap();
    assert_eq!(t.figure, "4.2");
    assert_eq!(t.claim, "Section 4.3.1: they align.");
    assert_eq!(t.notes, "");
}

#[test]
fn mistakes_in_the_table_name_their_key() {
    for (table, key, part) in [
        (
            "[thesis]\nfigure = \"4.2\"\nclaim = \"c\"\nnote = \"typo\"\n",
            Some("thesis.note"),
            "unknown",
        ),
        (
            "[thesis]\nfigure = \"\"\nclaim = \"c\"\n",
            Some("thesis.figure"),
            "must name the figure",
        ),
        (
            "[thesis]\nfigure = \"4.2\"\nclaim = \"  \"\n",
            Some("thesis.claim"),
            "must state",
        ),
        (
            "[thesis]\nfigure = 4.2\nclaim = \"c\"\n",
            Some("thesis.figure"),
            "",
        ),
        // A missing field is reported by the TOML reader at the table that lacks it.
        (
            "[thesis]\nfigure = \"4.2\"\n",
            Some("thesis"),
            "missing field `claim`",
        ),
    ] {
        let text = format!("{MINIMAL}{table}");
        let e = load(&text).expect_err(table);
        assert_eq!(e.file, Path::new("scn/thesis.toml"), "{e}");
        assert_eq!(e.key.as_deref(), key, "{table}: {e}");
        assert!(e.message.contains(part), "{table}: {e}");
        assert!(e.line.is_some(), "{e}");
    }
}

/// `fig4_5_scheduled_parallel_sub` -> `"4.5"`.
fn figure_of(stem: &str) -> String {
    let mut parts = stem.trim_start_matches("fig").split('_');
    format!("{}.{}", parts.next().unwrap(), parts.next().unwrap())
}

#[test]
fn every_shipped_figure_scenario_names_its_figure() {
    let dir = workspace().join("models/scenarios");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_str().unwrap().to_owned();
        if !stem.starts_with("fig") || path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, stem, "{}: name and file differ", path.display());
        let t = s
            .thesis
            .unwrap_or_else(|| panic!("{}: no [thesis] table", path.display()));
        assert_eq!(t.figure, figure_of(&stem), "{}", path.display());
        assert!(t.claim.len() > 40, "{}: claim too short", path.display());
        assert!(
            t.claim.contains("ection") || t.claim.contains("hapter"),
            "{}: the claim names no section",
            path.display()
        );
        seen += 1;
    }
    assert!(seen >= 4, "only {seen} fig* scenarios in {}", dir.display());
}
