//! The variable table (like `config.h` of the Reference FMUs) and the generated
//! `modelDescription.xml`. One source of truth: the frame's table is built from
//! [`VARIABLES`], and the instance and the XML read it.

use crate::error::Error;
use crate::model::vr;
use fmi_export::{Causality, Guid, TableBuilder, Value, VarType, Variability, VariableTable};

const REAL: VarType = VarType::Float64;
const PARAMETER: Causality = Causality::Parameter;
const INPUT: Causality = Causality::Input;
const OUTPUT: Causality = Causality::Output;
const ZERO: Option<Value> = Some(Value::Float64(0.0));

/// The model identifier: the name of the shared library and of the FMU.
pub const MODEL_IDENTIFIER: &str = "Feedthrough";

/// The GUID the FMU checks in `fmi2Instantiate`.
pub const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/// The default experiment of the model description: 0 to 2 s in steps of 0.1 s.
pub const DEFAULT_STOP_TIME: f64 = 2.0;
pub const DEFAULT_STEP_SIZE: f64 = 0.1;

/// One scalar variable of the model description.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub value_reference: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// The start value, `None` for calculated outputs.
    pub start: Option<Value>,
    pub description: &'static str,
}

const fn var(
    name: &'static str,
    value_reference: u32,
    ty: VarType,
    causality: Causality,
    variability: Variability,
    start: Option<Value>,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        value_reference,
        ty,
        causality,
        variability,
        start,
        description,
    }
}

/// Every variable, in the order of the model description (their 1-based index there is
/// their position here plus one).
pub const VARIABLES: [Variable; 12] = [
    var(
        "Float64_fixed_parameter",
        vr::FIXED_PARAMETER,
        REAL,
        PARAMETER,
        Variability::Fixed,
        ZERO,
        "A fixed parameter; adds to Float64_parameter_sum",
    ),
    var(
        "Float64_tunable_parameter",
        vr::TUNABLE_PARAMETER,
        REAL,
        PARAMETER,
        Variability::Tunable,
        ZERO,
        "A tunable parameter; adds to Float64_parameter_sum",
    ),
    var(
        "Float64_continuous_input",
        vr::CONTINUOUS_INPUT,
        REAL,
        INPUT,
        Variability::Continuous,
        ZERO,
        "A continuous Real input",
    ),
    var(
        "Float64_continuous_output",
        vr::CONTINUOUS_OUTPUT,
        REAL,
        OUTPUT,
        Variability::Continuous,
        None,
        "Float64_continuous_input at the left end of the last step",
    ),
    var(
        "Float64_discrete_input",
        vr::DISCRETE_INPUT,
        REAL,
        INPUT,
        Variability::Discrete,
        ZERO,
        "A discrete Real input",
    ),
    var(
        "Float64_discrete_output",
        vr::DISCRETE_OUTPUT,
        REAL,
        OUTPUT,
        Variability::Discrete,
        None,
        "Float64_discrete_input at the left end of the last step",
    ),
    var(
        "Int32_input",
        vr::INTEGER_INPUT,
        VarType::Int32,
        INPUT,
        Variability::Discrete,
        Some(Value::Int32(0)),
        "An Integer input",
    ),
    var(
        "Int32_output",
        vr::INTEGER_OUTPUT,
        VarType::Int32,
        OUTPUT,
        Variability::Discrete,
        None,
        "Int32_input at the left end of the last step",
    ),
    var(
        "Boolean_input",
        vr::BOOLEAN_INPUT,
        VarType::Boolean,
        INPUT,
        Variability::Discrete,
        Some(Value::Boolean(false)),
        "A Boolean input",
    ),
    var(
        "Boolean_output",
        vr::BOOLEAN_OUTPUT,
        VarType::Boolean,
        OUTPUT,
        Variability::Discrete,
        None,
        "Boolean_input at the left end of the last step",
    ),
    var(
        "Float64_parameter_sum",
        vr::PARAMETER_SUM,
        REAL,
        OUTPUT,
        Variability::Discrete,
        None,
        "Float64_fixed_parameter + Float64_tunable_parameter at the left end of the last step",
    ),
    var(
        "String_output",
        vr::STRING_OUTPUT,
        VarType::String,
        OUTPUT,
        Variability::Discrete,
        None,
        "Always \"Feedthrough\" (fmpy and the harness leave String outputs out of results)",
    ),
];

/// The variable table of the frame, declaring `guid` (normally [`GUID`]; a different one
/// makes an FMU whose instantiation fails, for tests of importers).
pub fn variable_table(guid: &str) -> Result<VariableTable<u32>, Error> {
    let mut t = TableBuilder::new(MODEL_IDENTIFIER, VARIABLES[0].value_reference);
    for (i, v) in VARIABLES.iter().enumerate() {
        if v.value_reference != VARIABLES[0].value_reference + i as u32 {
            return Err(Error::NotConsecutive(v.name));
        }
        if v.ty == VarType::String {
            t.add_string(
                v.name,
                v.value_reference,
                v.causality,
                v.variability,
                None,
                v.description,
            );
        } else {
            t.add(
                v.name,
                v.value_reference,
                v.ty,
                v.causality,
                v.variability,
                v.start,
                None,
                v.description,
            );
        }
    }
    Ok(t.build(Guid::Fixed(guid.to_string()))?)
}

/// The `modelDescription.xml` of the FMU, declaring `guid` (see [`variable_table`]),
/// written from the frame's variable table in the layout of the Modelica Reference FMUs'
/// descriptions (one attribute a line in the root, `<!-- index -->` comments, the
/// attributes of each variable in their order). The importer's tests read this text as an
/// FMU that our own frame did not write, and edit it by line and attribute, so it keeps this
/// layout rather than the frame's.
pub fn model_description_xml(guid: &str) -> String {
    let table = variable_table(guid).expect("the table of VARIABLES is valid (tested)");
    let mut xml = String::new();
    xml.push_str(&format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Feedthrough"
  guid="{guid}"
  description="Real, Integer and Boolean inputs fed through to outputs at the left end of each step"
  generationTool="feedthrough_fmu {version}"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="{MODEL_IDENTIFIER}"
    canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <LogCategories>
    <Category name="logEvents" description="Calls and their arguments"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="{DEFAULT_STOP_TIME}" stepSize="{DEFAULT_STEP_SIZE}"/>
  <ModelVariables>
"#,
        guid = escape(guid),
        version = env!("CARGO_PKG_VERSION"),
    ));
    for (i, v) in table.variables().iter().enumerate() {
        xml.push_str(&format!(
            "    <!-- {index} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\" description=\"{}\">\n",
            v.name,
            v.value_reference,
            v.causality().name(),
            v.variability().name(),
            escape(&v.description),
            index = i + 1,
        ));
        // Reals as the shortest decimal (`0`, not `0.0`), as the Reference FMUs write them.
        let start = match v.start {
            Some(Value::Float64(x)) => Some(x.to_string()),
            Some(other) => Some(other.xml_literal()),
            None => v.string_start().map(escape),
        };
        let ty = v.ty().fmi2_name();
        match start {
            Some(start) => xml.push_str(&format!("      <{ty} start=\"{start}\"/>\n")),
            None => xml.push_str(&format!("      <{ty}/>\n")),
        }
        xml.push_str("    </ScalarVariable>\n");
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = table
        .variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality() == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    for index in &outputs {
        xml.push_str(&format!("      <Unknown index=\"{index}\"/>\n"));
    }
    xml.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for index in &outputs {
        xml.push_str(&format!("      <Unknown index=\"{index}\"/>\n"));
    }
    xml.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    xml
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_match_the_model_and_its_start_values() {
        let table = variable_table(GUID).unwrap();
        let model = crate::model::Feedthrough::default();
        for v in table.variables() {
            let value = match v.ty() {
                VarType::Float64 => model.get_real(v.value_reference).map(Value::Float64),
                VarType::Int32 => model.get_integer(v.value_reference).map(Value::Int32),
                VarType::Boolean => model.get_boolean(v.value_reference).map(Value::Boolean),
                VarType::String => {
                    assert!(model.get_string(v.value_reference).is_ok(), "{}", v.name);
                    continue;
                }
            };
            let value = value.unwrap_or_else(|e| panic!("{}: {e}", v.name));
            if let Some(start) = v.start {
                assert_eq!(value, start, "{}", v.name);
            }
        }
    }

    #[test]
    fn xml_declares_the_guid_and_every_variable() {
        let xml = model_description_xml(GUID);
        assert!(xml.contains(&format!("guid=\"{GUID}\"")));
        for v in VARIABLES {
            assert!(xml.contains(&format!("name=\"{}\"", v.name)));
        }
        // Six outputs, each in Outputs and InitialUnknowns.
        assert_eq!(xml.matches("<Unknown index=").count(), 2 * 6);
        assert!(xml.contains("<String/>"));
    }
}
