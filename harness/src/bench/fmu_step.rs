//! FMU: the cost of one `fmi2DoStep` of the controller FMU through [`crate::fmu`] (the real
//! dlopen'd library), with 4 and 15 neighbours (the default 16-vehicle FMU) and 63 (the
//! 64-vehicle FMU), observer on and off, both observer integrators; and of the whole exchange
//! of one control period (set the inputs, step, get every output), which is what the closed
//! loop pays per vehicle and period.

use anyhow::{anyhow, Context as _};
use std::path::Path;
use std::time::Instant;

use crate::fmu::{Fmu, Instance, Value};

use super::stats::{samples, seconds_since, Spread};
use super::table::Table;
use super::Sizes;

/// The neighbours of the largest case, measured on an FMU with that many slots.
pub const LARGE_NEIGHBOURS: usize = 63;

/// The control period of the testbed (20 Hz).
const CONTROL_DT: f64 = 0.05;

/// One measured configuration.
#[derive(Clone, Copy, Debug)]
struct Case {
    neighbours: usize,
    observer: Option<Integrator>,
}

#[derive(Clone, Copy, Debug)]
enum Integrator {
    Euler,
    Exact,
}

impl Integrator {
    /// The FMU's `observer_integrator` value.
    fn code(self) -> i32 {
        match self {
            Integrator::Euler => 1,
            Integrator::Exact => 2,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Integrator::Euler => "forward Euler",
            Integrator::Exact => "exact (FOH)",
        }
    }
}

/// Value references of the inputs and outputs, looked up once.
struct Wiring {
    /// x, y, course, speed, turn_rate, depth, then nbr[j].x, .y, .course per neighbour slot.
    reals_in: Vec<u32>,
    /// nbr[j].valid per slot.
    valid: Vec<u32>,
    /// Every Real output.
    reals_out: Vec<u32>,
    slots: usize,
}

impl Wiring {
    fn new(instance: &Instance) -> anyhow::Result<Wiring> {
        let md = instance.model_description();
        let vr = |name: &str| {
            md.variable(name)
                .map(|v| v.value_reference)
                .ok_or_else(|| anyhow!("the controller FMU has no variable {name:?}"))
        };
        let mut reals_in = Vec::new();
        for name in ["x", "y", "course", "speed", "turn_rate", "depth"] {
            reals_in.push(vr(name)?);
        }
        let slots = neighbour_slots(md);
        let mut valid = Vec::new();
        for j in 1..=slots {
            for field in ["x", "y", "course"] {
                reals_in.push(vr(&format!("nbr[{j}].{field}"))?);
            }
            valid.push(vr(&format!("nbr[{j}].valid"))?);
        }
        let reals_out = md
            .output_variables()
            .filter(|v| v.ty == crate::fmu::VariableType::Real)
            .map(|v| v.value_reference)
            .collect();
        Ok(Wiring {
            reals_in,
            valid,
            reals_out,
            slots,
        })
    }
}

/// The number of neighbour slots M of a controller FMU: `nbr[1]` to `nbr[M]`.
pub fn neighbour_slots(md: &crate::fmu::ModelDescription) -> usize {
    (1..)
        .take_while(|j| md.variable(&format!("nbr[{j}].x")).is_some())
        .count()
}

/// The scripted measurements at time `t`: the vehicle cruises along x at 1.3 m/s; neighbour
/// j holds station 3 m away on its own bearing with a slow weave, so that every relative
/// position and course changes from sample to sample.
fn inputs_at(t: f64, active: usize, slots: usize, reals: &mut [f64], valid: &mut [bool]) {
    let speed = 1.3;
    reals[..6].copy_from_slice(&[speed * t, 0.0, 0.0, speed, 0.0, 1.0]);
    for (j, (cells, valid)) in reals[6..]
        .chunks_exact_mut(3)
        .zip(valid.iter_mut())
        .take(slots)
        .enumerate()
    {
        let bearing = j as f64 * 0.7;
        let weave = 0.2 * t + j as f64;
        cells[0] = speed * t + 3.0 * bearing.cos();
        cells[1] = 3.0 * bearing.sin() + 0.5 * weave.sin();
        cells[2] = 0.1 * weave.cos();
        *valid = j < active;
    }
}

/// (seconds per fmi2DoStep, seconds per control period) over `steps` periods of `case`.
fn measure(fmu: &Fmu, case: Case, steps: usize) -> anyhow::Result<(f64, f64)> {
    let fail = |e: crate::fmu::FmuError| anyhow!("FMU bench: {e}");
    let mut instance = fmu.instantiate("bench", false).map_err(fail)?;
    let wiring = Wiring::new(&instance)?;
    if case.neighbours > wiring.slots {
        return Err(anyhow!(
            "FMU bench: {} neighbours asked, the FMU has {} slots (pack it with --max-vehicles {})",
            case.neighbours,
            wiring.slots,
            case.neighbours + 1
        ));
    }
    instance.setup_experiment(None, 0.0, None).map_err(fail)?;
    instance
        .set_value("use_observer", &Value::Boolean(case.observer.is_some()))
        .map_err(fail)?;
    if let Some(integrator) = case.observer {
        instance
            .set_value("observer_integrator", &Value::Integer(integrator.code()))
            .map_err(fail)?;
    }
    let mut reals = vec![0.0; wiring.reals_in.len()];
    let mut valid = vec![false; wiring.valid.len()];
    let mut outputs = vec![0.0; wiring.reals_out.len()];
    instance.enter_initialization_mode().map_err(fail)?;
    // Every slot once (the unused ones invalid), then per period only the slots in use, as
    // the closed loop's FMU bank exchanges them.
    inputs_at(0.0, case.neighbours, wiring.slots, &mut reals, &mut valid);
    instance.set_real(&wiring.reals_in, &reals).map_err(fail)?;
    instance.set_boolean(&wiring.valid, &valid).map_err(fail)?;
    instance.exit_initialization_mode().map_err(fail)?;
    let used_reals = 6 + 3 * case.neighbours;
    let used_outputs = wiring.reals_out.len() - 5 * (wiring.slots - case.neighbours);
    let mut in_step = 0.0;
    let start = Instant::now();
    for n in 0..steps {
        let t = n as f64 * CONTROL_DT;
        inputs_at(t, case.neighbours, case.neighbours, &mut reals, &mut valid);
        instance
            .set_real(&wiring.reals_in[..used_reals], &reals[..used_reals])
            .map_err(fail)?;
        instance
            .set_boolean(&wiring.valid[..case.neighbours], &valid[..case.neighbours])
            .map_err(fail)?;
        let step_start = Instant::now();
        instance.do_step(t, CONTROL_DT, true).map_err(fail)?;
        in_step += seconds_since(step_start);
        instance
            .get_real(
                &wiring.reals_out[..used_outputs],
                &mut outputs[..used_outputs],
            )
            .map_err(fail)?;
    }
    let period = seconds_since(start);
    if !outputs.iter().all(|x| x.is_finite()) {
        return Err(anyhow!(
            "FMU bench: the controller's outputs are not finite"
        ));
    }
    instance.terminate().map_err(fail)?;
    Ok((in_step / steps as f64, period / steps as f64))
}

/// The FMU section, on the controller FMU at `fmu_path` (at least 15 neighbour slots) and
/// the one at `large_path` (at least [`LARGE_NEIGHBOURS`] slots).
pub fn section(fmu_path: &Path, large_path: &Path, sizes: &Sizes) -> anyhow::Result<Table> {
    let fmu = Fmu::open(fmu_path).context("FMU bench")?;
    let large = Fmu::open(large_path).context("FMU bench")?;
    let steps = sizes.fmu_steps;
    let mut table = Table::new(
        "FMU: one fmi2DoStep of the controller, through the importer",
        &[
            "neighbours",
            "observer",
            "us per fmi2DoStep",
            "us per period (set, step, get)",
        ],
    );
    for (fmu, neighbours) in [(&fmu, 4), (&fmu, 15), (&large, LARGE_NEIGHBOURS)] {
        for observer in [None, Some(Integrator::Euler), Some(Integrator::Exact)] {
            let case = Case {
                neighbours,
                observer,
            };
            let mut periods = Vec::new();
            let steps_only = samples(sizes.repeat, || {
                let (step, period) = measure(fmu, case, steps)?;
                periods.push(period);
                Ok::<f64, anyhow::Error>(step)
            })?;
            // The first period figure is the warm-up's.
            let periods = &periods[1..];
            table.row(vec![
                neighbours.to_string(),
                observer.map_or("off", Integrator::name).to_owned(),
                Spread::of(&steps_only).scaled(1e6).show(""),
                Spread::of(periods).scaled(1e6).show(""),
            ]);
        }
    }
    table.note(format!(
        "FMUs: {} ({} neighbour slots) for 4 and 15 neighbours, {} ({} slots) for {LARGE_NEIGHBOURS}; {steps} control periods of {CONTROL_DT} s per sample, median [min, max] over {} samples",
        super::shown(fmu_path),
        neighbour_slots(fmu.model_description()),
        super::shown(large_path),
        neighbour_slots(large.model_description()),
        sizes.repeat
    ));
    table.note("a period sets the own Real inputs and those of the neighbour slots in use with their valid flags, steps, and gets the scalar outputs and those of the slots in use, as the closed loop's FMU bank does (the unused slots are set invalid once, at initialisation); targets: under 1.5 us per period with 4 neighbours, under 10 us with 63");
    Ok(table)
}
