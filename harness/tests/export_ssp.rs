//! `harness export`: what the SSP system cannot express is refused by key, and the exported
//! `SystemStructure.ssd`, read back with roxmltree, has the components, parameter bindings,
//! connections and OSP step sizes of the scenario. Needs the packed controller and fleet FMUs
//! (built here when missing). That libcosim runs the export and agrees with `harness run` is
//! checked by tests/fmpy/test_libcosim.py.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod support;

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::Path;
use std::process::Command;

use harness::export::{check, export};
use harness::run::vehicle_params;
use harness::scenario::{ParamValue, Scenario};

use support::{controller_fmu, packed_fmu, workspace};

fn fleet_fmu() -> std::path::PathBuf {
    packed_fmu("plant_fmu", "pack_fleet", "SubmarineFleet.fmu")
}

fn default_text() -> String {
    std::fs::read_to_string(workspace().join("models/scenarios/default.toml"))
        .unwrap()
        .replace(
            "\"../albacore.toml\"",
            &format!(
                "{:?}",
                workspace()
                    .join("models/albacore.toml")
                    .display()
                    .to_string()
            ),
        )
}

fn load(text: &str) -> Scenario {
    Scenario::from_toml_str(text, Path::new("exp.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The refusal of `text`: its message names the file and `key`.
fn refused(text: &str, key: &str) -> String {
    let e = check(&load(text)).expect_err("must be refused").to_string();
    assert!(e.starts_with("exp.toml: "), "{e}");
    assert!(e.contains(&format!(": {key}: ")), "{key}: {e}");
    e
}

#[test]
fn what_ssp_cannot_express_is_refused_by_key() {
    let base = default_text();
    check(&load(&base)).unwrap();
    refused(
        &format!(
            "{base}\n[[virtual]]\nkind = \"straight\"\nx = 0.0\ny = 0.0\ncourse = 0.0\nspeed = 1.0\n"
        ),
        "virtual",
    );
    refused(&format!("{base}\n[radio]\nmax_depth = 3.0\n"), "radio");
    let e = refused(
        &base.replace("latency = 0 ", "latency = 2 "),
        "controller.latency",
    );
    assert!(e.contains("2 control period"), "{e}");
    refused(&base.replace("seed = 1 ", "seed = 3000000000 "), "seed");
    // 1/3 s is no whole number of nanoseconds.
    let e = refused(
        &base
            .replace("physics_hz = 200", "physics_hz = 300")
            .replace("control_hz = 20", "control_hz = 3")
            .replace("mocap_hz = 20", "mocap_hz = 3")
            .replace("log_hz = 20", "log_hz = 3"),
        "rates.control_hz",
    );
    assert!(e.contains("nanoseconds"), "{e}");
    let particle =
        std::fs::read_to_string(workspace().join("models/scenarios/fig2_3_circular_particle.toml"))
            .unwrap();
    refused(&particle, "plant");
}

#[test]
fn a_refused_scenario_fails_the_command_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("radio.toml");
    std::fs::write(
        &scenario,
        format!("{}\n[radio]\nmax_depth = 3.0\n", default_text()),
    )
    .unwrap();
    let out = dir.path().join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_harness"))
        .arg("export")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("radio.toml: radio: "), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn a_fleet_fmu_packed_for_fewer_boats_is_named_with_the_fix() {
    let text = default_text().replace("count = 5", "count = 17");
    let text = text.replace("x = [-4.0, 4.0]", "x = [-20.0, 20.0]");
    let scenario = load(&text);
    let dir = tempfile::tempdir().unwrap();
    let e = export(&scenario, &controller_fmu(), &fleet_fmu(), dir.path())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--max-vehicles 17"), "{e}");
}

/// Attribute `name` of `node`.
fn attr<'a>(node: roxmltree::Node<'a, '_>, name: &str) -> &'a str {
    node.attribute(name)
        .unwrap_or_else(|| panic!("<{}> without {name}", node.tag_name().name()))
}

fn children<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    tag: &'a str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> + 'a {
    node.descendants()
        .filter(move |n| n.is_element() && n.tag_name().name() == tag)
}

#[test]
fn the_default_scenario_exports_every_component_binding_and_connection() {
    let text = default_text();
    let scenario = load(&text);
    let params = vehicle_params(&scenario).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = export(&scenario, &controller_fmu(), &fleet_fmu(), dir.path()).unwrap();
    let xml = std::fs::read_to_string(dir.path().join("SystemStructure.ssd")).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "SystemStructureDescription");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://ssp-standard.org/SSP1/SystemStructureDescription")
    );
    assert_eq!(attr(root, "version"), "1.0");

    // One fleet and five controllers, every one stepped at the control period.
    let components: Vec<_> = children(root, "Component").collect();
    let names: Vec<&str> = components.iter().map(|c| attr(*c, "name")).collect();
    assert_eq!(
        names,
        [
            "fleet",
            "controller_1",
            "controller_2",
            "controller_3",
            "controller_4",
            "controller_5"
        ]
    );
    for c in &components {
        let source = attr(*c, "source");
        assert!(dir.path().join(source).is_file(), "{source}");
        let hints: Vec<_> = children(*c, "StepSizeHint").collect();
        assert_eq!(hints.len(), 1);
        assert_eq!(attr(hints[0], "value"), "0.05");
    }
    let algorithm: Vec<_> = children(root, "FixedStepAlgorithm").collect();
    assert_eq!(algorithm.len(), 1);
    assert_eq!(attr(algorithm[0], "baseStepSize"), "0.05");
    let experiment = children(root, "DefaultExperiment").next().unwrap();
    assert_eq!(attr(experiment, "stopTime"), "120.0");
    for a in children(root, "Annotation") {
        assert_eq!(attr(a, "type"), "com.opensimulationplatform");
    }

    // Connections: per controller 6 own inputs, 4 x 4 neighbour inputs, 3 commands.
    let connections: Vec<(String, String, String, String)> = children(root, "Connection")
        .map(|c| {
            (
                attr(c, "startElement").to_owned(),
                attr(c, "startConnector").to_owned(),
                attr(c, "endElement").to_owned(),
                attr(c, "endConnector").to_owned(),
            )
        })
        .collect();
    assert_eq!(connections.len(), 5 * (6 + 4 * 4 + 3));
    assert_eq!(connections.len(), report.system.connections.len());
    // Every input is fed exactly once, and every end is a declared connector of the right kind.
    let ends: BTreeSet<(&str, &str)> = connections
        .iter()
        .map(|c| (c.2.as_str(), c.3.as_str()))
        .collect();
    assert_eq!(ends.len(), connections.len());
    let mut declared = BTreeMap::new();
    for c in &components {
        for k in children(*c, "Connector") {
            declared.insert(
                (attr(*c, "name").to_owned(), attr(k, "name").to_owned()),
                attr(k, "kind").to_owned(),
            );
        }
    }
    for (se, sc, ee, ec) in &connections {
        assert_eq!(declared[&(se.clone(), sc.clone())], "output", "{se}.{sc}");
        assert_eq!(declared[&(ee.clone(), ec.clone())], "input", "{ee}.{ec}");
    }
    let has = |s: &str, sc: &str, e: &str, ec: &str| {
        connections.contains(&(s.into(), sc.into(), e.into(), ec.into()))
    };
    // Vehicle 3 (1-based): its own pose, its slots in index order skipping itself, its commands.
    assert!(has("fleet", "veh[3].x", "controller_3", "x"));
    assert!(has(
        "fleet",
        "veh[3].turn_rate",
        "controller_3",
        "turn_rate"
    ));
    assert!(has("fleet", "veh[1].x", "controller_3", "nbr[1].x"));
    assert!(has("fleet", "veh[2].valid", "controller_3", "nbr[2].valid"));
    assert!(has(
        "fleet",
        "veh[4].course",
        "controller_3",
        "nbr[3].course"
    ));
    assert!(has("fleet", "veh[5].y", "controller_3", "nbr[4].y"));
    assert!(has(
        "controller_3",
        "thrust_cmd",
        "fleet",
        "veh[3].thrust_cmd"
    ));
    assert!(has(
        "controller_3",
        "turn_rate_cmd",
        "fleet",
        "veh[3].turn_rate_cmd"
    ));
    assert!(!has("fleet", "veh[3].x", "controller_3", "nbr[3].x"));

    // Parameter bindings: the scenario's controller parameters, and the fleet's scenario.
    let bindings = |c: roxmltree::Node| -> BTreeMap<String, (String, String)> {
        children(c, "Parameter")
            .map(|p| {
                let v = p.children().find(|n| n.is_element()).unwrap();
                (
                    attr(p, "name").to_owned(),
                    (v.tag_name().name().to_owned(), attr(v, "value").to_owned()),
                )
            })
            .collect()
    };
    for (k, c) in components[1..].iter().enumerate() {
        let b = bindings(*c);
        assert_eq!(b.len(), scenario.controller.parameters[k].len());
        assert_eq!(b["formation"], ("Integer".into(), "1".into()));
        assert_eq!(b["use_observer"], ("Boolean".into(), "true".into()));
        assert_eq!(b["schedule_slope"], ("Real".into(), "9.99".into()));
        for (name, value) in &scenario.controller.parameters[k] {
            let expected = match value {
                ParamValue::Real(v) => ("Real", format!("{v:?}")),
                ParamValue::Integer(v) => ("Integer", v.to_string()),
                ParamValue::Boolean(v) => ("Boolean", v.to_string()),
            };
            assert_eq!(b[name], (expected.0.to_owned(), expected.1), "{name}");
        }
    }
    let fleet = bindings(components[0]);
    assert_eq!(fleet["vehicles"], ("Integer".into(), "5".into()));
    assert_eq!(fleet["seed"], ("Integer".into(), "1".into()));
    assert_eq!(fleet["physics_hz"], ("Integer".into(), "200".into()));
    assert_eq!(fleet["tank"], ("Boolean".into(), "false".into()));
    assert_eq!(
        fleet["vehicle.table_4_1.mass"],
        ("Real".into(), "7.79".into())
    );
    assert_eq!(
        fleet["vehicle.table_4_1.inertia[1]"],
        ("Real".into(), "0.212".into())
    );
    for (k, i) in scenario.initial.iter().enumerate() {
        let v = |s: &str| {
            fleet[&format!("veh[{}].{s}", k + 1)]
                .1
                .parse::<f64>()
                .unwrap()
        };
        assert_eq!(
            (v("x0"), v("y0"), v("course0"), v("speed0")),
            (i.x, i.y, i.course, 1.0)
        );
        assert_eq!(v("depth0"), params[k].depth_setpoint);
    }

    // The .ssp holds the same .ssd and both FMUs byte for byte.
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&report.ssp).unwrap()).unwrap();
    assert_eq!(report.ssp, dir.path().join("default.ssp"));
    let mut entries: Vec<String> = zip.file_names().map(str::to_owned).collect();
    entries.sort();
    assert_eq!(
        entries,
        [
            "SystemStructure.ssd",
            "resources/FormationController.fmu",
            "resources/SubmarineFleet.fmu"
        ]
    );
    for name in entries {
        let mut bytes = Vec::new();
        zip.by_name(&name).unwrap().read_to_end(&mut bytes).unwrap();
        assert_eq!(
            bytes,
            std::fs::read(dir.path().join(&name)).unwrap(),
            "{name}"
        );
    }
}
