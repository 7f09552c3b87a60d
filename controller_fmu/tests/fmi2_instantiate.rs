//! fmi2Instantiate: GUID check, group size from resources/config.txt, refusals, and many
//! independent instances in one process.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod fmi2_support;

use controller_fmu::control::{Controller, Inputs, NeighbourInputs, Params};
use controller_fmu::fmi2::{self, config::config_text, VariableTable};
use fmi::*;
use fmi2_support::{instantiate_with, table, vr, Fmu};
use std::path::PathBuf;

fn resource_dir(tag: &str, config: Option<&str>) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fmi2_instantiate_{tag}_{}", std::process::id()))
        .join("with space")
        .join("resources");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("config.txt");
    match config {
        Some(text) => std::fs::write(&path, text).unwrap(),
        None => {
            let _ = std::fs::remove_file(&path);
        }
    }
    dir
}

fn uri_forms(dir: &std::path::Path) -> Vec<String> {
    let path = dir.to_str().unwrap().replace(' ', "%20");
    vec![
        format!("file://{path}"),
        format!("file://{path}/"),
        format!("file:{path}"),
        format!("file:{path}/"),
    ]
}

#[test]
fn guid_mismatch_gives_null_and_says_why() {
    let log = instantiate_with("v", fmi2Type::CoSimulation, "{not-the-guid}", None, false)
        .err()
        .expect("a wrong GUID must give NULL");
    assert!(
        log.iter().any(|l| l.status == fmi2Status::Error.0
            && l.message
                .contains("fmi2Instantiate: GUID {not-the-guid} does not match")
            && l.message.contains(table().guid())),
        "{log:?}"
    );
    // The GUID of another group size is a mismatch too.
    let other = VariableTable::new(8).unwrap();
    assert_ne!(other.guid(), table().guid());
    assert!(instantiate_with("v", fmi2Type::CoSimulation, other.guid(), None, false).is_err());
}

#[test]
fn model_exchange_and_null_arguments_are_refused() {
    let log = instantiate_with("v", fmi2Type::ModelExchange, table().guid(), None, false)
        .err()
        .expect("ModelExchange must give NULL");
    assert!(
        log.iter().any(|l| l.message.contains("co-simulation only")),
        "{log:?}"
    );
    let guid = std::ffi::CString::new(table().guid()).unwrap();
    // SAFETY: a NULL callbacks pointer must be refused without being read.
    let c = unsafe {
        fmi2::fmi2Instantiate(
            c"v".as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            fmi2False,
            fmi2False,
        )
    };
    assert!(c.is_null());
}

#[test]
fn group_size_comes_from_the_resource_config_in_every_uri_form() {
    let dir = resource_dir("size32", Some(&config_text(32)));
    let guid32 = VariableTable::new(32).unwrap().guid().to_string();
    for uri in uri_forms(&dir) {
        let mut fmu = instantiate_with("v", fmi2Type::CoSimulation, &guid32, Some(&uri), true)
            .unwrap_or_else(|log| panic!("{uri}: {log:?}"));
        let messages = fmu.messages();
        assert!(
            messages
                .iter()
                .any(|m| m.contains("groups of up to 32 vehicles")),
            "{uri}: {messages:?}"
        );
        fmu.initialize(0.0);
        // 31 neighbours: nbr[31] exists, and the reference after the last one does not.
        let t32 = VariableTable::new(32).unwrap();
        let last = t32.by_name("nbr[31].est_v").unwrap().value_reference;
        assert_eq!(last as usize, t32.variables().len() - 1);
        assert_eq!(fmu.get_real(&[last]).unwrap(), vec![0.0]);
        let status = fmu.get_real(&[last + 1]).unwrap_err();
        fmu.assert_error(status, &["unknown value reference"]);
        // The default GUID does not fit an FMU packed for 32.
        let log = instantiate_with(
            "v",
            fmi2Type::CoSimulation,
            table().guid(),
            Some(&uri),
            false,
        )
        .err()
        .expect("default GUID with a 32-vehicle config must give NULL");
        assert!(
            log.iter().any(|l| l.message.contains("up to 32 vehicles")),
            "{log:?}"
        );
    }
}

#[test]
fn missing_config_means_the_default_and_a_bad_one_is_an_error() {
    let dir = resource_dir("missing", None);
    for uri in uri_forms(&dir) {
        assert!(
            instantiate_with(
                "v",
                fmi2Type::CoSimulation,
                table().guid(),
                Some(&uri),
                false
            )
            .is_ok(),
            "{uri}"
        );
    }
    let dir = resource_dir("bad", Some("max_vehicles = lots\n"));
    let uri = &uri_forms(&dir)[0];
    let log = instantiate_with(
        "v",
        fmi2Type::CoSimulation,
        table().guid(),
        Some(uri),
        false,
    )
    .err()
    .expect("a malformed config must give NULL");
    assert!(
        log.iter()
            .any(|l| l.message.contains("config.txt:1") && l.message.contains("lots")),
        "{log:?}"
    );
    let log = instantiate_with(
        "v",
        fmi2Type::CoSimulation,
        table().guid(),
        Some("http://x/r"),
        false,
    )
    .err()
    .expect("a non-file URI must give NULL");
    assert!(
        log.iter().any(|l| l.message.contains("not a file: URI")),
        "{log:?}"
    );
}

#[test]
fn the_logger_gets_percent_s_and_the_instance_name() {
    let mut fmu = instantiate_with(
        "50% of 100%s",
        fmi2Type::CoSimulation,
        table().guid(),
        None,
        false,
    )
    .unwrap();
    let status = fmu.set_real(&[9999], &[1.0]);
    let log = fmu.log();
    assert_eq!(status, fmi2Status::Error);
    assert!(!log.is_empty());
    for line in &log {
        assert!(line.format_ok, "{line:?}");
        assert_eq!(line.instance, "50% of 100%s");
        assert_eq!(line.category, "logStatusError");
        assert_eq!(line.status, fmi2Status::Error.0);
    }
}

fn inputs(x: f64, y: f64, course: f64, neighbour: (f64, f64, f64)) -> Inputs {
    let mut inputs = Inputs {
        neighbours: vec![NeighbourInputs::default(); 15],
        ..Default::default()
    };
    inputs.own.x = x;
    inputs.own.y = y;
    inputs.own.course = course;
    inputs.own.speed = 1.0;
    inputs.neighbours[0] = NeighbourInputs {
        x: neighbour.0,
        y: neighbour.1,
        course: neighbour.2,
        valid: true,
    };
    inputs
}

fn set_inputs(fmu: &Fmu, i: &Inputs) {
    let names = [
        "x",
        "y",
        "course",
        "speed",
        "nbr[1].x",
        "nbr[1].y",
        "nbr[1].course",
    ];
    let n = i.neighbours[0];
    let values = [
        i.own.x,
        i.own.y,
        i.own.course,
        i.own.speed,
        n.x,
        n.y,
        n.course,
    ];
    assert_eq!(fmu.set_real(&names.map(vr), &values), fmi2Status::OK);
    assert_eq!(
        fmu.set_boolean(&[vr("nbr[1].valid")], &[true]),
        fmi2Status::OK
    );
}

/// Two instances stepped alternately, with different parameters and inputs, each equal to
/// its own pure-Rust controller.
#[test]
fn two_instances_are_independent() {
    let mut a = Fmu::new();
    let mut b = Fmu::new();
    assert_eq!(b.set_integer(&[vr("formation")], &[2]), fmi2Status::OK);
    assert_eq!(b.set_real(&[vr("K")], &[1.0]), fmi2Status::OK);
    a.initialize(0.0);
    b.initialize(0.0);
    let mut pa = Controller::new(Params::default(), 15).unwrap();
    let pb_params = Params {
        formation: controller_fmu::control::Formation::Circular,
        k: 1.0,
        ..Params::default()
    };
    let mut pb = Controller::new(pb_params, 15).unwrap();
    let outputs: Vec<u32> = fmi2_support::output_names().iter().map(|n| vr(n)).collect();
    let h = 0.05;
    for n in 0..40 {
        let t = n as f64 * h;
        let ia = inputs(t, 0.1 * t, 0.3, (2.0 + t, 1.0, 0.5 - 0.01 * t));
        let ib = inputs(-t, 2.0, -1.0 + 0.02 * t, (-3.0, 0.5 * t, 2.0));
        set_inputs(&a, &ia);
        set_inputs(&b, &ib);
        assert_eq!(a.do_step(t, h), fmi2Status::OK, "{:?}", a.messages());
        assert_eq!(b.do_step(t, h), fmi2Status::OK, "{:?}", b.messages());
        let (oa, ob) = (pa.step(t, &ia), pb.step(t, &ib));
        let got_a = a.get_real(&outputs).unwrap();
        let got_b = b.get_real(&outputs).unwrap();
        assert_eq!(got_a, fmi2_support::flatten(&oa), "instance a, t = {t}");
        assert_eq!(got_b, fmi2_support::flatten(&ob), "instance b, t = {t}");
    }
}
