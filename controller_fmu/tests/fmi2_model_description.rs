//! The generated modelDescription.xml against the variable table and the contract names of
//! the README's "The controller FMU", and the 34 symbols of the built shared library.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
use controller_fmu::fmi2::{model_description_xml, VariableTable};
use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::process::Command;

fn parse(xml: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(xml).expect("well-formed XML")
}

#[test]
fn value_references_are_unique_and_match_the_table() {
    for n in [1, 2, 16, 32] {
        let table = VariableTable::new(n).unwrap();
        let xml = model_description_xml(&table).unwrap();
        let doc = parse(&xml);
        let vars: Vec<_> = doc
            .descendants()
            .filter(|e| e.has_tag_name("ScalarVariable"))
            .collect();
        assert_eq!(vars.len(), table.variables().len());
        assert_eq!(
            vars.len(),
            20 + 6 + 6 + 9 * (n - 1),
            "20 parameters, 6 inputs, 6 outputs, 9 per neighbour"
        );
        let mut seen_vr = HashSet::new();
        let mut seen_name = HashSet::new();
        for (e, v) in vars.iter().zip(table.variables()) {
            let vr: u32 = e.attribute("valueReference").unwrap().parse().unwrap();
            assert!(seen_vr.insert(vr), "duplicate value reference {vr}");
            assert!(
                seen_name.insert(e.attribute("name").unwrap()),
                "duplicate name"
            );
            assert_eq!(vr, v.value_reference);
            assert_eq!(e.attribute("name"), Some(v.name.as_str()));
            assert_eq!(e.attribute("causality"), Some(v.causality().name()));
            assert_eq!(e.attribute("variability"), Some(v.variability().name()));
            let typed = e.children().find(|c| c.is_element()).unwrap();
            assert_eq!(typed.tag_name().name(), v.ty().fmi2_name());
            assert_eq!(
                typed.attribute("start").is_some(),
                v.start.is_some(),
                "{}",
                v.name
            );
        }
    }
}

/// The names and kinds of the README's "The controller FMU", spelled out here.
#[test]
fn contract_names_types_and_causalities() {
    let table = VariableTable::new(16).unwrap();
    let xml = model_description_xml(&table).unwrap();
    let doc = parse(&xml);
    let vars: HashMap<&str, roxmltree::Node> = doc
        .descendants()
        .filter(|e| e.has_tag_name("ScalarVariable"))
        .map(|e| (e.attribute("name").unwrap(), e))
        .collect();
    let check = |name: &str, ty: &str, causality: &str, variability: &str| {
        let e = vars.get(name).unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(e.attribute("causality"), Some(causality), "{name}");
        assert_eq!(e.attribute("variability"), Some(variability), "{name}");
        let typed = e.children().find(|c| c.is_element()).unwrap();
        assert_eq!(typed.tag_name().name(), ty, "{name}");
    };
    for p in ["formation", "observer_integrator", "observer_kind"] {
        check(p, "Integer", "parameter", "fixed");
    }
    for p in ["use_observer", "gain_schedule"] {
        check(p, "Boolean", "parameter", "fixed");
    }
    for p in [
        "K",
        "Kp",
        "omega0",
        "K1",
        "K2",
        "schedule_slope",
        "schedule_offset",
        "depth_setpoint",
        "depth_kp",
        "depth_ki",
        "elevator_limit",
        "thrust",
        "turn_rate_limit",
    ] {
        check(p, "Real", "parameter", "tunable");
    }
    for i in ["x", "y", "course", "speed", "turn_rate", "depth"] {
        check(i, "Real", "input", "continuous");
    }
    for o in [
        "turn_rate_cmd",
        "steer_cmd",
        "elevator_cmd",
        "thrust_cmd",
        "order_estimate",
        "K_effective",
    ] {
        check(o, "Real", "output", "discrete");
    }
    for j in 1..=15 {
        for f in ["x", "y", "course"] {
            check(&format!("nbr[{j}].{f}"), "Real", "input", "continuous");
        }
        check(&format!("nbr[{j}].valid"), "Boolean", "input", "discrete");
        for f in ["rel_course", "est_x", "est_y", "est_s", "est_v"] {
            check(&format!("nbr[{j}].{f}"), "Real", "output", "discrete");
        }
    }
    assert!(!vars.contains_key("nbr[16].x") && !vars.contains_key("nbr[0].x"));
    // Thesis defaults as start values.
    let start = |name: &str| {
        let e = vars[name].children().find(|c| c.is_element()).unwrap();
        e.attribute("start").unwrap().to_string()
    };
    assert_eq!(start("K"), "-1.0");
    assert_eq!(start("Kp"), "1.0");
    assert_eq!(start("omega0"), "0.25");
    assert_eq!(start("K1"), "10.0");
    assert_eq!(start("K2"), "100.0");
    assert_eq!(start("formation"), "1");
    assert_eq!(start("gain_schedule"), "false");
    assert_eq!(start("thrust"), "0.1");
}

#[test]
fn header_capabilities_and_model_structure() {
    let table = VariableTable::new(16).unwrap();
    let xml = model_description_xml(&table).unwrap();
    let doc = parse(&xml);
    let root = doc.root_element();
    assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
    assert_eq!(root.attribute("guid"), Some(table.guid()));
    assert_eq!(
        root.attribute("variableNamingConvention"),
        Some("structured")
    );
    let cs = root
        .children()
        .find(|e| e.has_tag_name("CoSimulation"))
        .unwrap();
    assert_eq!(cs.attribute("modelIdentifier"), Some("FormationController"));
    for (flag, value) in [
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(cs.attribute(flag), Some(value), "{flag}");
    }
    let order: Vec<&str> = root
        .children()
        .filter(|e| e.is_element())
        .map(|e| e.tag_name().name())
        .collect();
    assert_eq!(
        order,
        [
            "CoSimulation",
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );
    let output_indices: Vec<usize> = table
        .variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.name.ends_with("_cmd")
                || v.name == "order_estimate"
                || v.name == "K_effective"
                || v.name.contains(".rel_course")
                || v.name.contains(".est_")
        })
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(output_indices.len(), 6 + 5 * 15);
    let structure = root
        .children()
        .find(|e| e.has_tag_name("ModelStructure"))
        .unwrap();
    for section in ["Outputs", "InitialUnknowns"] {
        let s = structure
            .children()
            .find(|e| e.has_tag_name(section))
            .unwrap();
        let got: Vec<usize> = s
            .children()
            .filter(|e| e.has_tag_name("Unknown"))
            .map(|e| e.attribute("index").unwrap().parse().unwrap())
            .collect();
        assert_eq!(got, output_indices, "{section}");
    }
}

#[test]
fn guid_changes_with_the_table() {
    let guids: HashSet<String> = [1, 2, 15, 16, 17, 32]
        .iter()
        .map(|&n| VariableTable::new(n).unwrap().guid().to_string())
        .collect();
    assert_eq!(guids.len(), 6);
    assert_eq!(
        VariableTable::new(16).unwrap().guid(),
        VariableTable::new(16).unwrap().guid()
    );
    let g = VariableTable::new(16).unwrap().guid().to_string();
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
    assert!(VariableTable::new(0).is_err());
    assert!(VariableTable::new(1001).is_err());
}

/// The cdylib cargo built for this test run (`deps/` next to the test executable).
fn built_library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [
        deps.join("libcontroller_fmu.so"),
        deps.parent().unwrap().join("libcontroller_fmu.so"),
    ]
    .into_iter()
    .find(|p| p.is_file())
    .expect("libcontroller_fmu.so next to the test executable")
}

#[test]
fn the_shared_library_exports_all_34_symbols() {
    let library = built_library();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&library)
        .output()
        .expect("nm (binutils) is needed to read the dynamic symbol table");
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    let exported: HashSet<&str> = table
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.len() == 3 && f[1] == "T").then(|| f[2])
        })
        .collect();
    let names: Vec<&str> = fmi::co_simulation_symbols().collect();
    assert_eq!(names.len(), 34);
    for name in &names {
        assert!(
            exported.contains(name),
            "{name} is not exported by {}",
            library.display()
        );
    }
    // Plain names: no prefixed duplicates.
    assert!(!exported
        .iter()
        .any(|s| s.starts_with("FormationController_")));
    // And dlopen finds them.
    // SAFETY: our own library; loading runs no initialisers of consequence.
    let lib = unsafe { libloading::Library::new(&library) }.unwrap();
    for name in names {
        // SAFETY: only the address is looked up, nothing is called.
        let symbol = unsafe { lib.get::<*const ()>(name.as_bytes()) };
        assert!(symbol.is_ok(), "dlsym {name}");
    }
}
