//! The variable table (like `config.h` of the Reference FMUs) and the generated
//! `modelDescription.xml`. One source of truth: the XML is written from [`VARIABLES`].

use crate::model::vr;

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
    /// `Real`, `Integer`, `Boolean` or `String`.
    pub ty: &'static str,
    pub causality: &'static str,
    pub variability: &'static str,
    /// The literal start value, `None` for calculated outputs.
    pub start: Option<&'static str>,
    pub description: &'static str,
}

const fn var(
    name: &'static str,
    value_reference: u32,
    ty: &'static str,
    causality: &'static str,
    variability: &'static str,
    start: Option<&'static str>,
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
        "Real",
        "parameter",
        "fixed",
        Some("0"),
        "A fixed parameter; adds to Float64_parameter_sum",
    ),
    var(
        "Float64_tunable_parameter",
        vr::TUNABLE_PARAMETER,
        "Real",
        "parameter",
        "tunable",
        Some("0"),
        "A tunable parameter; adds to Float64_parameter_sum",
    ),
    var(
        "Float64_continuous_input",
        vr::CONTINUOUS_INPUT,
        "Real",
        "input",
        "continuous",
        Some("0"),
        "A continuous Real input",
    ),
    var(
        "Float64_continuous_output",
        vr::CONTINUOUS_OUTPUT,
        "Real",
        "output",
        "continuous",
        None,
        "Float64_continuous_input at the left end of the last step",
    ),
    var(
        "Float64_discrete_input",
        vr::DISCRETE_INPUT,
        "Real",
        "input",
        "discrete",
        Some("0"),
        "A discrete Real input",
    ),
    var(
        "Float64_discrete_output",
        vr::DISCRETE_OUTPUT,
        "Real",
        "output",
        "discrete",
        None,
        "Float64_discrete_input at the left end of the last step",
    ),
    var(
        "Int32_input",
        vr::INTEGER_INPUT,
        "Integer",
        "input",
        "discrete",
        Some("0"),
        "An Integer input",
    ),
    var(
        "Int32_output",
        vr::INTEGER_OUTPUT,
        "Integer",
        "output",
        "discrete",
        None,
        "Int32_input at the left end of the last step",
    ),
    var(
        "Boolean_input",
        vr::BOOLEAN_INPUT,
        "Boolean",
        "input",
        "discrete",
        Some("false"),
        "A Boolean input",
    ),
    var(
        "Boolean_output",
        vr::BOOLEAN_OUTPUT,
        "Boolean",
        "output",
        "discrete",
        None,
        "Boolean_input at the left end of the last step",
    ),
    var(
        "Float64_parameter_sum",
        vr::PARAMETER_SUM,
        "Real",
        "output",
        "discrete",
        None,
        "Float64_fixed_parameter + Float64_tunable_parameter at the left end of the last step",
    ),
    var(
        "String_output",
        vr::STRING_OUTPUT,
        "String",
        "output",
        "discrete",
        None,
        "Always \"Feedthrough\" (fmpy and the harness leave String outputs out of results)",
    ),
];

/// The `modelDescription.xml` of the FMU, declaring `guid` (normally [`GUID`]; a different
/// one makes an FMU whose instantiation fails, for tests of importers).
pub fn model_description_xml(guid: &str) -> String {
    let mut xml = String::new();
    xml.push_str(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Feedthrough"
  guid=""#,
    );
    xml.push_str(&escape(guid));
    xml.push_str(&format!(
        r#""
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
        version = env!("CARGO_PKG_VERSION"),
    ));
    for (i, v) in VARIABLES.iter().enumerate() {
        xml.push_str(&format!(
            "    <!-- {index} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\" description=\"{}\">\n",
            v.name,
            v.value_reference,
            v.causality,
            v.variability,
            escape(v.description),
            index = i + 1,
        ));
        match v.start {
            Some(start) => xml.push_str(&format!("      <{} start=\"{start}\"/>\n", v.ty)),
            None => xml.push_str(&format!("      <{}/>\n", v.ty)),
        }
        xml.push_str("    </ScalarVariable>\n");
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output")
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
    use std::collections::HashSet;

    #[test]
    fn value_references_are_unique_and_match_the_model() {
        let vrs: HashSet<u32> = VARIABLES.iter().map(|v| v.value_reference).collect();
        assert_eq!(vrs.len(), VARIABLES.len());
        let names: HashSet<&str> = VARIABLES.iter().map(|v| v.name).collect();
        assert_eq!(names.len(), VARIABLES.len());
        let model = crate::model::Feedthrough::default();
        for v in VARIABLES {
            let readable = match v.ty {
                "Real" => model.get_real(v.value_reference).is_ok(),
                "Integer" => model.get_integer(v.value_reference).is_ok(),
                "Boolean" => model.get_boolean(v.value_reference).is_ok(),
                "String" => model.get_string(v.value_reference).is_ok(),
                _ => false,
            };
            assert!(readable, "{} is not readable by its type", v.name);
        }
    }

    #[test]
    fn start_values_match_the_model_defaults() {
        let model = crate::model::Feedthrough::default();
        for v in VARIABLES.iter().filter(|v| v.start.is_some()) {
            let start = v.start.unwrap();
            match v.ty {
                "Real" => assert_eq!(
                    model.get_real(v.value_reference).unwrap(),
                    start.parse::<f64>().unwrap()
                ),
                "Integer" => assert_eq!(
                    model.get_integer(v.value_reference).unwrap(),
                    start.parse::<i32>().unwrap()
                ),
                "Boolean" => assert_eq!(
                    model.get_boolean(v.value_reference).unwrap(),
                    start == "true"
                ),
                _ => unreachable!(),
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
