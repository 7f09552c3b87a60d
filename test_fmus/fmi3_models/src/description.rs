//! `modelDescription.xml` (FMI 3.0) of each model, from its variable list.
use std::fmt::Write;

use crate::models::Model;

/// The model description of `model`, declaring `token` as its instantiation token (the
/// library accepts only the model's own, so another token makes a broken FMU for tests).
pub fn model_description_xml(model: &Model, token: &str) -> String {
    let mut x = String::new();
    let _ = write(&mut x, model, token);
    x
}

fn write(x: &mut String, m: &Model, token: &str) -> std::fmt::Result {
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{token}" description="{d}" generationTool="fmi3_test_fmus {v}">"#,
        id = m.id,
        d = m.description,
        v = env!("CARGO_PKG_VERSION")
    )?;
    write!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true""#,
        m.id
    )?;
    if let Some(h) = m.fixed_internal_step {
        write!(x, r#" fixedInternalStepSize="{h:?}""#)?;
    }
    writeln!(x, r#" hasEventMode="false"/>"#)?;
    writeln!(x, "  <LogCategories>")?;
    writeln!(
        x,
        r#"    <Category name="logEvents" description="what each call did"/>"#
    )?;
    writeln!(
        x,
        r#"    <Category name="logStatusError" description="refused calls"/>"#
    )?;
    writeln!(x, "  </LogCategories>")?;
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{:?}"/>"#,
        m.stop_time
    )?;
    writeln!(x, "  <ModelVariables>")?;
    for (vr, v) in m.vars.iter().enumerate() {
        write!(
            x,
            r#"    <{} name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{}""#,
            v.ty.name(),
            v.name,
            v.description,
            v.causality,
            v.variability
        )?;
        if let Some(i) = v.initial {
            write!(x, r#" initial="{i}""#)?;
        }
        if let Some(s) = v.start {
            write!(x, r#" start="{}""#, s.literal())?;
        }
        writeln!(x, "/>")?;
    }
    writeln!(x, "  </ModelVariables>")?;
    writeln!(x, "  <ModelStructure>")?;
    let outputs = m
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output");
    for (vr, _) in outputs.clone() {
        writeln!(x, r#"    <Output valueReference="{vr}"/>"#)?;
    }
    for (vr, v) in outputs {
        if v.initial == Some("calculated") {
            writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#)?;
        }
    }
    writeln!(x, "  </ModelStructure>")?;
    writeln!(x, "</fmiModelDescription>")
}
