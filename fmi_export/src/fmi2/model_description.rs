//! `modelDescription.xml`, generated from the [`VariableTable`] and a [`Description`].
//!
//! The rules fmpy 0.3.32 enforces and how they are met: parameters `fixed`/`tunable` with `initial="exact"` and a start; inputs with a
//! start and no `initial`; Integer and Boolean never continuous; Integer starts as integer
//! literals; outputs `initial="calculated"` without a start; the XSD element order
//! (CoSimulation, UnitDefinitions, LogCategories, DefaultExperiment, ModelVariables,
//! ModelStructure); ModelStructure/Outputs exactly the outputs and InitialUnknowns exactly
//! the outputs with `initial="calculated"` (the set fmpy expects); every unit declared.
use crate::logger::Category;
use crate::variables::{Causality, VariableTable};
use std::fmt::Write;

/// What the model description says besides the variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    /// The model identifier (the library's name).
    pub model_identifier: &'static str,
    /// The model's description attribute.
    pub description: String,
    /// The crate version, written as `version` and in `generationTool`.
    pub version: &'static str,
    /// `generationTool` without the version: `"controller_fmu pack"`.
    pub generation_tool: &'static str,
    /// Names like `nbr[3].est_v` (structured) or plain ones (flat).
    pub structured_names: bool,
    /// DefaultExperiment start time, stop time and step size.
    pub start_time: f64,
    /// The default experiment's stop time, s.
    pub stop_time: f64,
    /// The default experiment's step size, s.
    pub step_size: f64,
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step_size: bool,
}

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
        "s" => r#"s="1""#,
        "kg" => r#"kg="1""#,
        "m2" => r#"m="2""#,
        "m3" => r#"m="3""#,
        "kg/m3" => r#"kg="1" m="-3""#,
        "m/s2" => r#"m="1" s="-2""#,
        "kg.m2" => r#"kg="1" m="2""#,
        "N" => r#"kg="1" m="1" s="-2""#,
        "N.m.s" => r#"kg="1" m="2" s="-1""#,
        "N.s" => r#"kg="1" m="1" s="-1""#,
        "N.m.s2" => r#"kg="1" m="2""#,
        "deg" => r#"rad="1" factor="0.017453292519943295""#,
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
pub(crate) fn declared_units<S>(table: &VariableTable<S>) -> crate::Result<Vec<&'static str>> {
    let mut units: Vec<&'static str> = Vec::new();
    for v in table.variables() {
        if let Some(u) = v.unit() {
            if base_unit(u).is_none() {
                return Err(crate::Error::UnknownUnit {
                    unit: u,
                    name: v.name.clone(),
                });
            }
            if !units.contains(&u) {
                units.push(u);
            }
        }
    }
    Ok(units)
}

/// `<UnitDefinitions>` (left out when no variable has a unit: the schema wants at least one
/// `<Unit>` in it). The same element in FMI 2.0 and 3.0.
pub(crate) fn write_units(x: &mut String, units: &[&str]) -> std::fmt::Result {
    if units.is_empty() {
        return Ok(());
    }
    writeln!(x, "  <UnitDefinitions>")?;
    for u in units {
        let base = base_unit(u).unwrap_or_default();
        writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit {base}/></Unit>"#,
            escape(u)
        )?;
    }
    writeln!(x, "  </UnitDefinitions>")
}

/// `<LogCategories>`: the same in FMI 2.0 and 3.0.
pub(crate) fn write_log_categories(x: &mut String) -> std::fmt::Result {
    writeln!(x, "  <LogCategories>")?;
    for c in Category::ALL {
        writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name(),
            escape(c.description())
        )?;
    }
    writeln!(x, "  </LogCategories>")
}

/// The complete `modelDescription.xml` for `table`.
pub fn model_description_xml<S>(
    info: &Description,
    table: &VariableTable<S>,
) -> crate::Result<String> {
    generate(info, table, write_xml)
}

/// The text `write` makes of the description (after checking every unit has a definition).
/// Shared with the FMI 3.0 description.
pub(crate) fn generate<S>(
    info: &Description,
    table: &VariableTable<S>,
    write: fn(&mut String, &Description, &VariableTable<S>, &[&str]) -> std::fmt::Result,
) -> crate::Result<String> {
    let units = declared_units(table)?;
    let mut x = String::new();
    // Writing to a String cannot fail.
    let _ = write(&mut x, info, table, &units);
    Ok(x)
}

/// The XML declaration and the `<fmiModelDescription>` start tag of FMI `version` ("2.0" or
/// "3.0"), the GUID as attribute `token` (`guid`, FMI 3.0's `instantiationToken`).
pub(crate) fn write_root<S>(
    x: &mut String,
    version: &str,
    token: &str,
    info: &Description,
    table: &VariableTable<S>,
) -> std::fmt::Result {
    writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="{version}" modelName="{id}" {token}="{guid}" description="{desc}" author="formation-cosim" version="{ver}" generationTool="{tool} {ver}" variableNamingConvention="{naming}">"#,
        id = info.model_identifier,
        guid = escape(table.guid()),
        desc = escape(&info.description),
        ver = info.version,
        tool = escape(info.generation_tool),
        naming = if info.structured_names {
            "structured"
        } else {
            "flat"
        },
    )
}

fn write_xml<S>(
    x: &mut String,
    info: &Description,
    table: &VariableTable<S>,
    units: &[&str],
) -> std::fmt::Result {
    write_root(x, "2.0", "guid", info, table)?;
    writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="{variable}" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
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
        write!(x, ">\n      <{}", v.ty().fmi2_name())?;
        if let Some(start) = v.start_literal() {
            write!(x, r#" start="{}""#, escape(&start))?;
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
