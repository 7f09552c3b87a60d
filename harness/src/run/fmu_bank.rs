//! The `fmu` controller backend: one instance of the controller FMU per vehicle, addressed by
//! the variable names of the contract, value references taken from the model
//! description. Values cross as `f64` and `bool` untouched, so this backend flies exactly
//! what the native one flies.

use std::path::Path;

use controller_fmu::control::{Inputs, NeighbourOutputs, Outputs};
use controller_fmu::fmi2::variables::{NeighbourInput, NeighbourOutput, Output, OwnInput, Slot};

use super::backend::{ControllerBank, StepError, StepFault};
use super::execute::RunError;
use crate::fmu::model_description::{Causality, VariableType};
use crate::fmu::{Fmu, Instance, ModelDescription};
use crate::scenario::{ParamValue, Scenario};

/// Value references of everything the harness sets and gets, for the neighbour slots in
/// use only (the first `used` of the FMU's slots).
struct References {
    own: Vec<u32>,
    /// Per slot in use: x, y, course (flattened).
    neighbour_reals: Vec<u32>,
    neighbour_valid: Vec<u32>,
    /// The six scalar outputs, then per slot in use the five neighbour outputs.
    outputs: Vec<u32>,
}

/// The controller FMU, instantiated once per vehicle. Per control period and instance it
/// exchanges only the neighbour slots in use (a group of five with a 16-slot FMU sets and
/// gets 4 slots); the unused slots are set invalid once, after initialisation, and never
/// touched again. Nothing is allocated per period.
pub struct FmuBank {
    instances: Vec<Instance>,
    refs: References,
    capacity: usize,
    /// Neighbour slots in use: the other vehicles, controlled and virtual.
    used: usize,
    // Dropped last: the instances borrow its library and unpacked files.
    _fmu: Fmu,
    // Scratch buffers, reused every step.
    reals: Vec<f64>,
    valid: Vec<bool>,
    out: Vec<f64>,
}

fn lookup(
    md: &ModelDescription,
    name: &str,
    ty: VariableType,
    causality: Causality,
    fmu: &Path,
) -> Result<u32, RunError> {
    let v = md.variable(name).ok_or_else(|| {
        RunError::setup(format!(
            "the FMU {} has no variable `{name}` (is it the formation controller FMU?)",
            fmu.display()
        ))
    })?;
    if v.ty != ty || v.causality != causality {
        return Err(RunError::setup(format!(
            "the FMU {}: variable `{name}` is a {} {}, expected a {} {}",
            fmu.display(),
            v.causality,
            v.ty,
            causality,
            ty
        )));
    }
    Ok(v.value_reference)
}

impl FmuBank {
    /// Open the FMU at `path` and make one initialised instance per vehicle of `scenario`,
    /// with the scenario's parameters set before initialisation.
    pub fn new(path: &Path, scenario: &Scenario) -> Result<Self, RunError> {
        let fmu = Fmu::open(path).map_err(|e| {
            RunError::setup(format!(
                "cannot load the controller FMU {}: {e}",
                path.display()
            ))
        })?;
        let md = fmu.model_description();
        let capacity = (0..)
            .take_while(|&j| {
                md.variable(&Slot::NeighbourIn(j, NeighbourInput::X).name())
                    .is_some()
            })
            .count();
        if capacity == 0 {
            return Err(RunError::setup(format!(
                "{}: this is not the formation controller: no variable `{}` (the FMU is model {:?})",
                path.display(),
                Slot::NeighbourIn(0, NeighbourInput::X).name(),
                md.model_name
            )));
        }
        if capacity < super::setup::neighbour_slots(scenario) {
            return Err(RunError::setup(format!(
                "{}: {}",
                path.display(),
                super::execute::too_few_slots(capacity, scenario)
            )));
        }
        let input = |name: &str, ty| lookup(md, name, ty, Causality::Input, path);
        let output = |name: &str| lookup(md, name, VariableType::Real, Causality::Output, path);
        let mut refs = References {
            own: OwnInput::ALL
                .iter()
                .map(|&o| input(&Slot::Own(o).name(), VariableType::Real))
                .collect::<Result<_, _>>()?,
            neighbour_reals: Vec::new(),
            neighbour_valid: Vec::new(),
            outputs: Output::ALL
                .iter()
                .map(|&o| output(&Slot::Out(o).name()))
                .collect::<Result<_, _>>()?,
        };
        // More neighbours than slots is the scheduler's error to report (it names the
        // `--max-vehicles` to repack with).
        let used = (scenario.vehicles() - 1 + scenario.virtual_vehicles.len()).min(capacity);
        let mut unused_reals = Vec::new();
        let mut unused_valid = Vec::new();
        for j in 0..capacity {
            let (reals, valid) = if j < used {
                (&mut refs.neighbour_reals, &mut refs.neighbour_valid)
            } else {
                (&mut unused_reals, &mut unused_valid)
            };
            for part in [NeighbourInput::X, NeighbourInput::Y, NeighbourInput::Course] {
                reals.push(input(
                    &Slot::NeighbourIn(j, part).name(),
                    VariableType::Real,
                )?);
            }
            valid.push(input(
                &Slot::NeighbourIn(j, NeighbourInput::Valid).name(),
                VariableType::Boolean,
            )?);
            if j < used {
                for part in NeighbourOutput::ALL {
                    refs.outputs
                        .push(output(&Slot::NeighbourOut(j, part).name())?);
                }
            }
        }
        let mut instances = Vec::with_capacity(scenario.vehicles());
        for (k, assignments) in scenario.controller.parameters.iter().enumerate() {
            let name = format!("vehicle{k}");
            let fail = |e: crate::fmu::FmuError| {
                RunError::setup(format!("controller FMU instance {name}: {e}"))
            };
            let mut inst = fmu.instantiate(&name, false).map_err(fail)?;
            inst.setup_experiment(None, 0.0, Some(scenario.duration))
                .map_err(fail)?;
            for (param, value) in assignments {
                let ty = match value {
                    ParamValue::Real(_) => VariableType::Real,
                    ParamValue::Integer(_) => VariableType::Integer,
                    ParamValue::Boolean(_) => VariableType::Boolean,
                };
                let vr = lookup(md, param, ty, Causality::Parameter, path)?;
                match *value {
                    ParamValue::Real(v) => inst.set_real(&[vr], &[v]),
                    ParamValue::Integer(v) => inst.set_integer(&[vr], &[v]),
                    ParamValue::Boolean(v) => inst.set_boolean(&[vr], &[v]),
                }
                .map_err(fail)?;
            }
            inst.enter_initialization_mode().map_err(fail)?;
            inst.exit_initialization_mode().map_err(fail)?;
            // The slots nobody fills, once: empty (0, 0, 0) and invalid, as the native
            // controllers see them every period.
            if !unused_valid.is_empty() {
                inst.set_real(&unused_reals, &vec![0.0; unused_reals.len()])
                    .map_err(fail)?;
                inst.set_boolean(&unused_valid, &vec![false; unused_valid.len()])
                    .map_err(fail)?;
            }
            instances.push(inst);
        }
        let n_out = refs.outputs.len();
        Ok(Self {
            instances,
            refs,
            capacity,
            used,
            _fmu: fmu,
            reals: Vec::with_capacity(3 * used),
            valid: Vec::with_capacity(used),
            out: vec![0.0; n_out],
        })
    }
}

impl ControllerBank for FmuBank {
    fn backend(&self) -> &'static str {
        "fmu"
    }

    fn capacity(&self) -> usize {
        self.capacity
    }

    fn step(
        &mut self,
        t: f64,
        h: f64,
        inputs: &[Inputs],
        outputs: &mut [Outputs],
    ) -> Result<(), StepError> {
        let fail = |inst: &Instance, error: crate::fmu::FmuError| StepFault::Fmu {
            instance: inst.name().to_owned(),
            error,
        };
        for ((inst, input), all) in self.instances.iter_mut().zip(inputs).zip(outputs) {
            let o = &input.own;
            let own = [o.x, o.y, o.course, o.speed, o.turn_rate, o.depth];
            inst.set_real(&self.refs.own, &own)
                .map_err(|e| fail(inst, e))?;
            self.reals.clear();
            self.valid.clear();
            for n in input.neighbours.iter().take(self.used) {
                self.reals.extend([n.x, n.y, n.course]);
                self.valid.push(n.valid);
            }
            if self.valid.len() != self.used {
                return Err(StepFault::NeighbourInputs {
                    instance: inst.name().to_owned(),
                    given: self.valid.len(),
                    used: self.used,
                }
                .into());
            }
            if self.used > 0 {
                inst.set_real(&self.refs.neighbour_reals, &self.reals)
                    .map_err(|e| fail(inst, e))?;
                inst.set_boolean(&self.refs.neighbour_valid, &self.valid)
                    .map_err(|e| fail(inst, e))?;
            }
            inst.do_step(t, h, true).map_err(|e| fail(inst, e))?;
            inst.get_real(&self.refs.outputs, &mut self.out)
                .map_err(|e| fail(inst, e))?;
            let v = &self.out;
            all.turn_rate_cmd = v[0];
            all.steer_cmd = v[1];
            all.elevator_cmd = v[2];
            all.thrust_cmd = v[3];
            all.order_estimate = v[4];
            all.k_effective = v[5];
            all.neighbours
                .resize(self.used, NeighbourOutputs::default());
            for (n, c) in all
                .neighbours
                .iter_mut()
                .zip(v[Output::ALL.len()..].chunks_exact(NeighbourOutput::ALL.len()))
            {
                *n = NeighbourOutputs {
                    rel_course: c[0],
                    est_x: c[1],
                    est_y: c[2],
                    est_s: c[3],
                    est_v: c[4],
                };
            }
        }
        Ok(())
    }
}

impl Drop for FmuBank {
    fn drop(&mut self) {
        for inst in &mut self.instances {
            // The run is over; a failing terminate has nothing left to report to.
            let _ = inst.terminate();
        }
    }
}
