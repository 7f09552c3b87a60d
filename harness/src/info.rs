//! `harness info FMU`: what the model description declares (model, GUID, capabilities,
//! default experiment) and a table of its variables. Reads only `modelDescription.xml`.

use std::fmt::Write;
use std::path::PathBuf;

use crate::fmu::{Fmu, ModelDescription};

/// Arguments of `harness info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The FMU file.
    pub fmu: PathBuf,
}

/// Print the description of the FMU to stdout.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let (md, platforms) = Fmu::read_model_description(&args.fmu)?;
    print!("{}", describe(&md, &platforms));
    Ok(())
}

/// The text `harness info` prints.
pub fn describe(md: &ModelDescription, platforms: &[String]) -> String {
    let mut out = String::new();
    let cs = &md.co_simulation;
    let fmi3 = md.version == crate::fmu::FmiVersion::Fmi3;
    let field = |out: &mut String, name: &str, value: &str| {
        let _ = writeln!(out, "{name:<26}{value}");
    };
    field(&mut out, "Model name", &md.model_name);
    if let Some(d) = &md.description {
        field(&mut out, "Description", d);
    }
    field(&mut out, "FMI version", &md.fmi_version);
    field(
        &mut out,
        if fmi3 { "Instantiation token" } else { "GUID" },
        &md.guid,
    );
    if let Some(tool) = &md.generation_tool {
        field(&mut out, "Generation tool", tool);
    }
    // fmpy's names and order of the interfaces ("FMI Type" in `fmpy info`).
    let mut types = Vec::new();
    if md.model_exchange.is_some() {
        types.push("Model Exchange");
    }
    if md.has_co_simulation {
        types.push("Co-Simulation");
    }
    field(&mut out, "FMI type", &types.join(", "));
    field(
        &mut out,
        "Interfaces",
        match (md.has_co_simulation, md.model_exchange.is_some()) {
            (true, true) => "CoSimulation, ModelExchange",
            (true, false) => "CoSimulation",
            _ => "ModelExchange",
        },
    );
    let identifier = match &md.model_exchange {
        Some(me) if !md.has_co_simulation => me,
        _ => &cs.model_identifier,
    };
    field(&mut out, "Model identifier", identifier);
    field(
        &mut out,
        "Platforms",
        &if platforms.is_empty() {
            "none".to_owned()
        } else {
            platforms.join(", ")
        },
    );
    let flags2 = [
        ("needsExecutionTool", cs.needs_execution_tool),
        (
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        ),
        ("canInterpolateInputs", cs.can_interpolate_inputs),
        ("canRunAsynchronuously", cs.can_run_asynchronuously),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        ),
        (
            "canNotUseMemoryManagementFunctions",
            cs.can_not_use_memory_management_functions,
        ),
        ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
        ("canSerializeFMUstate", cs.can_serialize_fmu_state),
        (
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        ),
    ];
    let flags3 = [
        ("needsExecutionTool", cs.needs_execution_tool),
        (
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        ),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        ),
        ("canGetAndSetFMUState", cs.can_get_and_set_fmu_state),
        ("canSerializeFMUState", cs.can_serialize_fmu_state),
        (
            "providesDirectionalDerivatives",
            cs.provides_directional_derivative,
        ),
        ("hasEventMode", cs.has_event_mode),
        (
            "providesIntermediateUpdate",
            cs.provides_intermediate_update,
        ),
        (
            "mightReturnEarlyFromDoStep",
            cs.might_return_early_from_do_step,
        ),
    ];
    let flags: &[(&str, bool)] = if fmi3 { &flags3 } else { &flags2 };
    let on: Vec<&str> = flags.iter().filter(|(_, v)| *v).map(|(n, _)| *n).collect();
    if md.has_co_simulation {
        field(
            &mut out,
            "Capabilities",
            &if on.is_empty() {
                "none".to_owned()
            } else {
                on.join(", ")
            },
        );
        field(
            &mut out,
            "maxOutputDerivativeOrder",
            &cs.max_output_derivative_order.to_string(),
        );
    } else {
        field(
            &mut out,
            "Co-simulation",
            "not supported (Model Exchange only): `harness simulate` and `harness run` need a co-simulation FMU",
        );
    }
    field(
        &mut out,
        "Continuous states",
        &md.derivatives.len().to_string(),
    );
    field(
        &mut out,
        "Event indicators",
        &md.number_of_event_indicators.to_string(),
    );
    if let Some(h) = cs.fixed_internal_step_size {
        field(&mut out, "fixedInternalStepSize", &h.to_string());
    }
    match &md.default_experiment {
        None => field(&mut out, "Default experiment", "none"),
        Some(e) => {
            let show = |x: Option<f64>| x.map_or("-".to_owned(), |x| x.to_string());
            field(
                &mut out,
                "Default experiment",
                &format!(
                    "startTime {}, stopTime {}, tolerance {}, stepSize {}",
                    show(e.start_time),
                    show(e.stop_time),
                    show(e.tolerance),
                    show(e.step_size)
                ),
            );
        }
    }

    let _ = writeln!(out, "\nVariables ({})", md.variables.len());
    let header = [
        "name",
        "vr",
        "type",
        "causality",
        "variability",
        "start",
        "description",
    ];
    let rows: Vec<[String; 7]> = md
        .variables
        .iter()
        .map(|v| {
            [
                v.name.clone(),
                v.value_reference.to_string(),
                v.type_name.clone(),
                v.causality.to_string(),
                v.variability.to_string(),
                v.start.as_ref().map_or(String::new(), |s| s.to_string()),
                v.description.clone().unwrap_or_default(),
            ]
        })
        .collect();
    let mut widths = header.map(|h| h.chars().count());
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut line = |cells: &[&str]| {
        let mut text = String::new();
        for (i, (cell, w)) in cells.iter().zip(widths).enumerate() {
            if i + 1 == cells.len() {
                text.push_str(cell);
            } else {
                let _ = write!(text, "{cell:<w$}  ");
            }
        }
        let _ = writeln!(out, "{}", text.trim_end());
    };
    line(&header);
    for row in &rows {
        let cells: Vec<&str> = row.iter().map(String::as_str).collect();
        line(&cells);
    }
    out
}
