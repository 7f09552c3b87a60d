//! `modelDescription.xml` of FMI 3.0, generated from the same [`VariableTable`] and
//! [`Description`] as the FMI 2.0 one.
//!
//! What fmpy 0.3.32 checks for FMI 3.0 and how it is met: the element order of
//! `fmi3ModelDescription.xsd` (CoSimulation, UnitDefinitions, LogCategories,
//! DefaultExperiment, ModelVariables, ModelStructure); exactly one independent variable
//! (`time`, no start); unique value references; parameters with `initial="exact"` and a
//! start, inputs with a start, outputs `initial="calculated"` without one; Int32 and Boolean
//! never continuous; `<Output>` exactly the outputs and `<InitialUnknown>` exactly the
//! outputs with `initial="calculated"`; every unit declared. A String start is a `<Start>`
//! child element in FMI 3.0, not an attribute.
use super::time_vr;
use crate::fmi2::model_description::{
    escape, generate, write_log_categories, write_root, write_units, Description,
};
use crate::model::VarType;
use crate::variables::{Causality, VariableTable};
use std::fmt::Write;

/// The complete FMI 3.0 `modelDescription.xml` for `table`.
pub fn model_description_xml3<S>(
    info: &Description,
    table: &VariableTable<S>,
) -> crate::Result<String> {
    generate(info, table, write_xml)
}

fn write_xml<S>(
    x: &mut String,
    info: &Description,
    table: &VariableTable<S>,
    units: &[&str],
) -> std::fmt::Result {
    write_root(x, "3.0", "instantiationToken", info, table)?;
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="{variable}" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>"#,
        id = info.model_identifier,
        variable = info.variable_step_size,
    )?;
    write_units(x, units)?;
    write_log_categories(x)?;
    writeln!(
        x,
        r#"  <DefaultExperiment startTime="{:?}" stopTime="{:?}" stepSize="{:?}"/>"#,
        info.start_time, info.stop_time, info.step_size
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
            ty = v.ty().fmi3_name(),
        )?;
        if let Some(initial) = v.initial() {
            write!(x, r#" initial="{initial}""#)?;
        }
        match (v.ty(), v.start_literal()) {
            (VarType::String, Some(start)) => {
                writeln!(x, ">")?;
                writeln!(x, r#"      <Start value="{}"/>"#, escape(&start))?;
                writeln!(x, "    </String>")?;
                continue;
            }
            (_, Some(start)) => write!(x, r#" start="{}""#, escape(&start))?,
            (_, None) => {}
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
