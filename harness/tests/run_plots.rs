//! The plots as the report shows them (each 32em wide, about 512 px): every SVG of a run has
//! one size, so plots side by side have the same height; no text is smaller than 13 px at
//! that width; and vehicle k has one colour in the trajectories, the depth and the estimate
//! errors (read from the SVGs themselves).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::collections::BTreeSet;
use std::process::Command;

use support::workspace;

/// The report's width of a plot, px (32em at 16 px).
const SHOWN_WIDTH: f64 = 512.0;

fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(&tag[at..at + tag[at..].find('"')?])
}

/// Every opening tag `<name ...>` of `svg`.
fn tags<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
        .collect()
}

/// The stroke colours of the polylines, in drawing order, each once.
fn line_colours(svg: &str) -> Vec<String> {
    let mut seen = Vec::new();
    for tag in tags(svg, "polyline") {
        if let Some(c) = attribute(tag, "stroke") {
            let c = c.to_ascii_lowercase();
            if !seen.contains(&c) {
                seen.push(c);
            }
        }
    }
    seen
}

#[test]
fn plots_share_a_size_readable_fonts_and_vehicle_colours() {
    let dir = tempfile::tempdir().unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_harness"))
        .current_dir(workspace())
        .args([
            "run",
            "models/scenarios/fig4_6_circular_observer_sub.toml",
            "--controller",
            "native",
            "--quiet",
            "--out",
        ])
        .arg(dir.path())
        .status()
        .unwrap();
    assert!(status.success());
    let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    let names = [
        "trajectories.svg",
        "order_parameter.svg",
        "center_spread.svg",
        "estimate_errors.svg",
        "depth.svg",
    ];
    let mut sizes = BTreeSet::new();
    for name in names {
        let svg = read(name);
        let root = tags(&svg, "svg")[0];
        let width: f64 = attribute(root, "width").unwrap().parse().unwrap();
        let height: f64 = attribute(root, "height").unwrap().parse().unwrap();
        sizes.insert((width as u32, height as u32));
        let fonts: Vec<f64> = tags(&svg, "text")
            .iter()
            .filter_map(|t| attribute(t, "font-size"))
            .map(|f| f.trim_end_matches("px").parse().unwrap())
            .collect();
        assert!(fonts.len() >= 8, "{name}: axis labels and ticks");
        let smallest = fonts.iter().cloned().fold(f64::INFINITY, f64::min) * SHOWN_WIDTH / width;
        assert!(smallest >= 13.0, "{name}: text of {smallest:.1} px at 32em");
    }
    assert_eq!(sizes.len(), 1, "one size for every plot: {sizes:?}");

    // Five submarines: the first five line colours of the trajectories are vehicles 0..4;
    // depth draws vehicle k in the same colour, the estimate errors each observer k.
    let vehicles: Vec<String> = line_colours(&read("trajectories.svg"))
        .into_iter()
        .take(5)
        .collect();
    assert_eq!(vehicles.len(), 5);
    assert_eq!(
        vehicles.iter().collect::<BTreeSet<_>>().len(),
        5,
        "distinct colours"
    );
    let depth = line_colours(&read("depth.svg"));
    assert_eq!(depth[..5], vehicles[..]);
    let errors = line_colours(&read("estimate_errors.svg"));
    assert_eq!(errors[..5], vehicles[..]);
}
