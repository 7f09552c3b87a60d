//! Every package in the workspace's dependency graph (normal, build and dev dependencies, all
//! targets) carries a licence that `deny.toml` allows; the failure names each crate.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
use std::path::Path;

#[test]
fn every_dependency_licence_is_on_the_allow_list() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let allowed = fmu_docs::allow::read_allow_list(&root.join("deny.toml")).unwrap();
    let metadata = cargo_metadata::MetadataCommand::new()
        .current_dir(root)
        .exec()
        .unwrap();
    assert!(metadata.packages.len() > 50, "the graph looks empty");
    let refused = fmu_docs::allow::refused(&metadata, &allowed);
    let lines: Vec<String> = refused.iter().map(ToString::to_string).collect();
    assert!(
        refused.is_empty(),
        "licences not on deny.toml's allow-list:\n{}",
        lines.join("\n")
    );
}

#[test]
fn a_copyleft_dependency_would_be_refused_by_name() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let allowed = fmu_docs::allow::read_allow_list(&root.join("deny.toml")).unwrap();
    let mut metadata = cargo_metadata::MetadataCommand::new()
        .current_dir(root)
        .no_deps()
        .exec()
        .unwrap();
    let mut fake = metadata.packages[0].clone();
    fake.name = "copyleft_crate".parse().unwrap();
    fake.license = Some("GPL-3.0-only".into());
    metadata.packages = vec![fake];
    let refused = fmu_docs::allow::refused(&metadata, &allowed);
    assert_eq!(refused.len(), 1);
    assert!(
        refused[0].to_string().starts_with("copyleft_crate "),
        "{}",
        refused[0]
    );
}
