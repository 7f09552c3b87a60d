//! Import FMI 2.0 and FMI 3.0 co-simulation FMUs and simulate one the way fmpy does.
//!
//! - [`fmu`]: open an archive ([`Fmu::open`]), read its `modelDescription.xml`
//!   ([`ModelDescription`]), load its library and drive an [`Instance`] through a safe, typed
//!   API whose errors ([`FmuError`]) name the call, the status and what the FMU logged;
//! - [`simulate`](mod@simulate): one FMU simulated exactly as fmpy 0.3.32's `simulate_fmu` does it (its
//!   input interpolation, its output grid, its CSV), so the two give the same numbers;
//! - [`crash`]: a handler that reports an FMU crashing the process as that FMU's error and
//!   removes the unpacked directories first.
//!
//! Reading a model description and resolving a simulation's times, as fmpy does (the
//! DefaultExperiment's `stepSize` is the output interval; a stop time given wins over the
//! DefaultExperiment's), runs without an FMU:
//!
//! ```
//! use fmi_import::fmu::model_description::parse;
//! use fmi_import::simulate::{default_output_variables, experiment, SimulationOptions};
//!
//! let md = parse(
//!     r#"<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{g}">
//!       <CoSimulation modelIdentifier="Gain"/>
//!       <DefaultExperiment startTime="0" stopTime="2" stepSize="0.5"/>
//!       <ModelVariables>
//!         <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
//!         <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
//!       </ModelVariables>
//!       <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
//!     </fmiModelDescription>"#,
//! )?;
//! let options = SimulationOptions { stop_time: Some(1.0), ..SimulationOptions::default() };
//! let exp = experiment(&md, &options)?;
//! assert_eq!((exp.start_time, exp.stop_time, exp.output_interval), (0.0, 1.0, 0.5));
//! let recorded: Vec<&str> = default_output_variables(&md).iter().map(|v| v.name.as_str()).collect();
//! assert_eq!(recorded, ["y"]);
//!
//! // A mistake is named by line, element and attribute.
//! let e = parse(r#"<fmiModelDescription modelName="Gain"/>"#).unwrap_err();
//! assert_eq!(e.to_string(), "line 1: <fmiModelDescription>: the attribute fmiVersion is missing");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Simulating an FMU file and writing fmpy's CSV:
//!
//! ```no_run
//! use fmi_import::simulate::{simulate, SimulationOptions};
//! use fmi_import::Fmu;
//!
//! let fmu = Fmu::open("Feedthrough.fmu".as_ref())?;
//! let options = SimulationOptions {
//!     stop_time: Some(2.0),
//!     output_interval: Some(0.1),
//!     ..SimulationOptions::default()
//! };
//! let result = simulate(&fmu, &options)?;
//! result.write_csv(&mut std::io::stdout())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod crash;
pub mod fmu;
pub mod simulate;

pub use fmu::{Fmu, FmuError, Instance, ModelDescription};
pub use simulate::{simulate, SimulateError, SimulationOptions, SimulationResult};
