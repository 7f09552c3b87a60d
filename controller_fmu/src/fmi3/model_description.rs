//! `modelDescription.xml` of FMI 3.0, generated from the same [`VariableTable`] as the FMI
//! 2.0 one.
//!
//! What fmpy 0.3.32 checks for FMI 3.0 and how it is met: the element order of
//! `fmi3ModelDescription.xsd` (CoSimulation, UnitDefinitions, LogCategories,
//! DefaultExperiment, ModelVariables, ModelStructure); exactly one independent variable
//! (`time`, no start); unique value references; parameters with `initial="exact"` and a
//! start, inputs with a start, outputs `initial="calculated"` without one; Int32 and Boolean
//! never continuous; `<Output>` exactly the outputs and `<InitialUnknown>` exactly the
//! outputs with `initial="calculated"`; every unit declared.
use super::{time_vr, type_name};
use crate::fmi2::logger::Category;
use crate::fmi2::model_description::{
    base_unit, declared_units, escape, DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME,
};
use crate::fmi2::variables::{Causality, VariableTable, MODEL_IDENTIFIER};
use std::fmt::Write;

/// The complete FMI 3.0 `modelDescription.xml` for `table`.
pub fn model_description_xml3(table: &VariableTable) -> Result<String, String> {
    let units = declared_units(table)?;
    let mut x = String::new();
    // Writing to a String cannot fail.
    let _ = write_xml(&mut x, table, &units);
    Ok(x)
}

fn write_xml(x: &mut String, table: &VariableTable, units: &[&str]) -> std::fmt::Result {
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{guid}" description="{desc}" author="formation-cosim" version="{ver}" generationTool="controller_fmu pack {ver}" variableNamingConvention="structured">"#,
        id = MODEL_IDENTIFIER,
        guid = table.guid(),
        desc = escape(&format!(
            "Observer-based formation controller of one vehicle, groups of up to {} vehicles",
            table.max_vehicles()
        )),
        ver = env!("CARGO_PKG_VERSION"),
    )?;
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>"#
    )?;

    writeln!(x, "  <UnitDefinitions>")?;
    for u in units {
        let base = base_unit(u).unwrap_or_default();
        writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit {base}/></Unit>"#,
            escape(u)
        )?;
    }
    writeln!(x, "  </UnitDefinitions>")?;

    writeln!(x, "  <LogCategories>")?;
    for c in Category::ALL {
        writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name(),
            escape(c.description())
        )?;
    }
    writeln!(x, "  </LogCategories>")?;

    writeln!(
        x,
        r#"  <DefaultExperiment startTime="{DEFAULT_START_TIME:?}" stopTime="{DEFAULT_STOP_TIME:?}" stepSize="{DEFAULT_STEP_SIZE:?}"/>"#
    )?;

    writeln!(x, "  <ModelVariables>")?;
    for v in table.variables() {
        write!(
            x,
            r#"    <{ty} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            escape(&v.name),
            v.value_reference,
            escape(&v.description),
            v.causality().name(),
            v.variability().name(),
            ty = type_name(v.ty()),
        )?;
        if let Some(initial) = v.initial() {
            write!(x, r#" initial="{initial}""#)?;
        }
        if let Some(start) = v.start {
            write!(x, r#" start="{}""#, start.xml_literal())?;
        }
        if let Some(u) = v.unit() {
            write!(x, r#" unit="{}""#, escape(u))?;
        }
        writeln!(x, "/>")?;
    }
    writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{}" description="simulation time" causality="independent" variability="continuous"/>"#,
        time_vr(table)
    )?;
    writeln!(x, "  </ModelVariables>")?;

    let outputs: Vec<u32> = table
        .variables()
        .iter()
        .filter(|v| v.causality() == Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    writeln!(x, "  <ModelStructure>")?;
    for vr in &outputs {
        writeln!(x, r#"    <Output valueReference="{vr}"/>"#)?;
    }
    // Every output is initial="calculated", so each is an initial unknown.
    for vr in &outputs {
        writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#)?;
    }
    writeln!(x, "  </ModelStructure>")?;
    writeln!(x, "</fmiModelDescription>")?;
    Ok(())
}
