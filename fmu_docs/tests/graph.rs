//! The licence collection on this workspace's own controller library: every crate `cargo
//! tree` names ships a licence text, and the entries carry each of them.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
use fmu_docs::{crates_in_binary, documentation_entries, ModelInfo};
use std::path::Path;

fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

#[test]
fn controller_library_crates_all_have_licence_files() {
    let crates = crates_in_binary(workspace(), "controller_fmu").unwrap();
    let names: Vec<_> = crates.iter().map(|c| c.name.as_str()).collect();
    // The library links these (its Cargo.toml), and not its dev-dependencies.
    for linked in ["nalgebra", "sha2", "zip", "fmi", "controller_fmu"] {
        assert!(names.contains(&linked), "{linked} missing from {names:?}");
    }
    for dev_only in ["proptest", "libloading", "roxmltree"] {
        assert!(!names.contains(&dev_only), "{dev_only} is a dev-dependency");
    }
    // Proc-macro crates run in the compiler and leave no code behind.
    assert!(!names.contains(&"clap_derive"), "{names:?}");
    for c in &crates {
        if c.ours {
            assert!(c.files.is_empty());
        } else {
            assert!(!c.files.is_empty(), "{} has no licence file", c.name);
            assert!(c.files.iter().all(|f| !f.text.is_empty()), "{}", c.name);
        }
    }
}

#[test]
fn entries_hold_every_licence_file_and_an_index() {
    let crates = crates_in_binary(workspace(), "controller_fmu").unwrap();
    let model = ModelInfo {
        model_name: "FormationController",
        model_identifier: "FormationController",
        description: "test <&>",
        fmi_version: "2.0",
        version: "0.1.0",
        guid: "{guid}",
        package: "controller_fmu",
    };
    let entries = documentation_entries(workspace(), &model, &crates).unwrap();
    let paths: Vec<_> = entries.iter().map(|(p, _)| p.as_str()).collect();
    assert!(paths.contains(&"documentation/index.html"));
    assert!(paths.contains(&"documentation/licenses/LICENSE-MIT"));
    assert!(paths.contains(&"documentation/licenses/LICENSE-APACHE"));
    for c in crates.iter().filter(|c| !c.ours) {
        for f in &c.files {
            let want = format!("documentation/licenses/{}/{}", c.folder(), f.name);
            assert!(paths.contains(&want.as_str()), "{want}");
        }
    }
    let index = &entries
        .iter()
        .find(|(p, _)| p == "documentation/index.html")
        .unwrap()
        .1;
    let index = String::from_utf8(index.clone()).unwrap();
    assert!(index.contains("{guid}") && index.contains("test &lt;&amp;&gt;"));
    assert!(index.contains("nalgebra"));
    let mut sorted = paths.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), paths.len(), "duplicate archive entries");
}
