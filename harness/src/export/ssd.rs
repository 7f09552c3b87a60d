//! The SSP 1.0 `SystemStructure.ssd` of a [`System`], with the Open Simulation Platform's
//! annotations for the fixed-step algorithm (`osp:FixedStepAlgorithm baseStepSize` on the
//! default experiment, `osp:StepSizeHint` on every component), as libcosim reads them.
//!
//! Every attribute value and text is escaped ([`crate::report::html::escape`] covers the
//! five characters XML reserves); numbers are written in Rust's shortest round-trip form, so
//! a reader gets back the exact `f64`.

use std::fmt::Write as _;

use super::{Component, ConnectorKind, System};
use crate::report::html::escape;
use crate::scenario::{ParamType, ParamValue};

/// The SSP namespaces, and the OSP one of the step-size annotations.
const NAMESPACES: &[(&str, &str)] = &[
    (
        "ssd",
        "http://ssp-standard.org/SSP1/SystemStructureDescription",
    ),
    ("ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
    (
        "ssv",
        "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    ),
    (
        "osp",
        "http://opensimulationplatform.com/SSP/OSPAnnotations",
    ),
];

/// The annotation type libcosim looks for.
const OSP_ANNOTATION: &str = "com.opensimulationplatform";

/// A number as the SSD writes it: shortest round trip (`0.05`, `1e-7`, `3.0`).
pub fn real(v: f64) -> String {
    format!("{v:?}")
}

/// The `.ssd` document of `system`.
pub fn write(system: &System) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = write!(x, "<ssd:SystemStructureDescription");
    for (prefix, uri) in NAMESPACES {
        let _ = write!(x, "\n    xmlns:{prefix}=\"{uri}\"");
    }
    let _ = writeln!(
        x,
        "\n    name=\"{}\" version=\"1.0\" generationTool=\"{}\">",
        escape(&system.name),
        escape(&system.generation_tool)
    );
    if !system.description.is_empty() {
        // The SSD has no description attribute on the root; an XML comment keeps it readable.
        let _ = writeln!(
            x,
            "  <!-- {} -->",
            escape(&system.description).replace("--", "- -")
        );
    }
    let _ = writeln!(x, "  <ssd:System name=\"{}\">", escape(&system.name));
    x.push_str("    <ssd:Elements>\n");
    for c in &system.components {
        component(&mut x, c, system.step_size);
    }
    x.push_str("    </ssd:Elements>\n");
    x.push_str("    <ssd:Connections>\n");
    for c in &system.connections {
        let _ = writeln!(
            x,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
            escape(&c.start.0),
            escape(&c.start.1),
            escape(&c.end.0),
            escape(&c.end.1)
        );
    }
    x.push_str("    </ssd:Connections>\n");
    x.push_str("  </ssd:System>\n");
    let _ = writeln!(
        x,
        "  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"{}\">",
        real(system.stop_time)
    );
    x.push_str("    <ssd:Annotations>\n");
    let _ = writeln!(
        x,
        "      <ssc:Annotation type=\"{OSP_ANNOTATION}\">\n        <osp:Algorithm>\n          <osp:FixedStepAlgorithm baseStepSize=\"{}\"/>\n        </osp:Algorithm>\n      </ssc:Annotation>",
        real(system.step_size)
    );
    x.push_str("    </ssd:Annotations>\n");
    x.push_str("  </ssd:DefaultExperiment>\n");
    x.push_str("</ssd:SystemStructureDescription>\n");
    x
}

fn component(x: &mut String, c: &Component, step_size: f64) {
    let _ = writeln!(
        x,
        "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\">",
        escape(&c.name),
        escape(&c.source)
    );
    x.push_str("        <ssd:Connectors>\n");
    for k in &c.connectors {
        let kind = match k.kind {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
        };
        let _ = writeln!(
            x,
            "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{}/></ssd:Connector>",
            escape(&k.name),
            type_name(k.ty)
        );
    }
    x.push_str("        </ssd:Connectors>\n");
    if !c.parameters.is_empty() {
        x.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
        let _ = writeln!(
            x,
            "              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>",
            escape(&c.name)
        );
        for (name, value) in &c.parameters {
            let (ty, text) = match value {
                ParamValue::Real(v) => ("Real", real(*v)),
                ParamValue::Integer(v) => ("Integer", v.to_string()),
                ParamValue::Boolean(v) => ("Boolean", v.to_string()),
            };
            let _ = writeln!(
                x,
                "                  <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{}\"/></ssv:Parameter>",
                escape(name),
                escape(&text)
            );
        }
        x.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
    }
    let _ = writeln!(
        x,
        "        <ssd:Annotations>\n          <ssc:Annotation type=\"{OSP_ANNOTATION}\">\n            <osp:StepSizeHint value=\"{}\"/>\n          </ssc:Annotation>\n        </ssd:Annotations>",
        real(step_size)
    );
    x.push_str("      </ssd:Component>\n");
}

fn type_name(ty: ParamType) -> &'static str {
    match ty {
        ParamType::Real => "Real",
        ParamType::Integer => "Integer",
        ParamType::Boolean => "Boolean",
    }
}
