//! `modelDescription.xml`, generated from the [`VariableTable`].
//!
//! The rules fmpy 0.3.32 enforces (docs/design.md, "FMI facts the code relies on") and how they
//! are met: parameters `fixed`/`tunable` with `initial="exact"` and a start; inputs with a
//! start and no `initial`; Integer and Boolean never continuous; Integer starts as integer
//! literals; outputs `initial="calculated"` without a start; the XSD element order
//! (CoSimulation, UnitDefinitions, LogCategories, DefaultExperiment, ModelVariables,
//! ModelStructure); ModelStructure/Outputs exactly the outputs and InitialUnknowns exactly
//! the outputs with `initial="calculated"` (the set fmpy expects); every unit declared.
use super::logger::Category;
use super::variables::{Causality, VariableTable, MODEL_IDENTIFIER};
use std::fmt::Write;

/// Start and stop time and communication step of the DefaultExperiment: the testbed's
/// 20 Hz control rate, 30 s (600 steps, below fmpy's 1000-step output limit).
pub const DEFAULT_START_TIME: f64 = 0.0;
pub const DEFAULT_STOP_TIME: f64 = 30.0;
pub const DEFAULT_STEP_SIZE: f64 = 0.05;

/// The SI base-unit exponents (kg, m, s, rad) of every unit string the table uses.
pub(crate) fn base_unit(unit: &str) -> Option<&'static str> {
    Some(match unit {
        "m" => r#"m="1""#,
        "rad" => r#"rad="1""#,
        "m/s" => r#"m="1" s="-1""#,
        "rad/s" => r#"rad="1" s="-1""#,
        "rad/s2" => r#"rad="1" s="-2""#,
        "rad/m" => r#"m="-1" rad="1""#,
        "1/s" => r#"s="-1""#,
        "1/s2" => r#"s="-2""#,
        "1/m" => r#"m="-1""#,
        "1/(m.s)" => r#"m="-1" s="-1""#,
        "m2/s3" => r#"m="2" s="-3""#,
        _ => return None,
    })
}

/// XML attribute escaping.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// The units the table uses, in first-use order; an error for one without a base-unit
/// definition. Shared with the FMI 3.0 description.
pub(crate) fn declared_units(table: &VariableTable) -> Result<Vec<&'static str>, String> {
    let mut units: Vec<&'static str> = Vec::new();
    for v in table.variables() {
        if let Some(u) = v.unit() {
            if base_unit(u).is_none() {
                return Err(format!(
                    "unit {u} of {} has no base-unit definition",
                    v.name
                ));
            }
            if !units.contains(&u) {
                units.push(u);
            }
        }
    }
    Ok(units)
}

/// The complete `modelDescription.xml` for `table`.
pub fn model_description_xml(table: &VariableTable) -> Result<String, String> {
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
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{desc}" author="formation-cosim" version="{ver}" generationTool="controller_fmu pack {ver}" variableNamingConvention="structured">"#,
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
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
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
    for (index, v) in table.variables().iter().enumerate() {
        writeln!(x, "    <!-- index {} -->", index + 1)?;
        write!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            escape(&v.name),
            v.value_reference,
            escape(&v.description),
            v.causality().name(),
            v.variability().name()
        )?;
        if let Some(initial) = v.initial() {
            write!(x, r#" initial="{initial}""#)?;
        }
        write!(x, ">\n      <{}", v.ty().name())?;
        if let Some(start) = v.start {
            write!(x, r#" start="{}""#, start.xml_literal())?;
        }
        if let Some(u) = v.unit() {
            write!(x, r#" unit="{}""#, escape(u))?;
        }
        writeln!(x, "/>\n    </ScalarVariable>")?;
    }
    writeln!(x, "  </ModelVariables>")?;

    // ModelStructure indices are 1-based positions in ModelVariables.
    let outputs: Vec<usize> = table
        .variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality() == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    writeln!(x, "  <ModelStructure>")?;
    writeln!(x, "    <Outputs>")?;
    for i in &outputs {
        writeln!(x, r#"      <Unknown index="{i}"/>"#)?;
    }
    writeln!(x, "    </Outputs>")?;
    // Every output is initial="calculated", so each is an initial unknown.
    writeln!(x, "    <InitialUnknowns>")?;
    for i in &outputs {
        writeln!(x, r#"      <Unknown index="{i}"/>"#)?;
    }
    writeln!(x, "    </InitialUnknowns>")?;
    writeln!(x, "  </ModelStructure>")?;
    writeln!(x, "</fmiModelDescription>")?;
    Ok(())
}
