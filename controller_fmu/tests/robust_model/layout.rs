//! The value-reference layout of the default FMU (groups of 16), rebuilt from the
//! documentation of controller_fmu/src/fmi2/variables.rs and the names of the README's "The controller FMU", and the
//! parameter fields of `control::Params` addressed by it.
use controller_fmu::control::{Formation, ObserverIntegrator, ObserverKind, Outputs, Params};

/// Neighbour slots of the default FMU (groups of 16).
pub const M: usize = 15;
/// The layout: the parameters, the 6 own inputs, the 6 scalar outputs, then a block of 9
/// per neighbour.
pub const N_PARAMS: usize = PARAMS.len();
pub const OWN_BASE: usize = N_PARAMS;
pub const OUT_BASE: usize = N_PARAMS + 6;
pub const NBR_BASE: usize = N_PARAMS + 12;
/// Value references 0 .. N_VARS exist.
pub const N_VARS: u32 = (NBR_BASE + 9 * M) as u32;

/// Value reference of field `f` (index into [`NBR`]) of neighbour j (0-based).
pub const fn nbr_vr(j: usize, f: usize) -> u32 {
    (NBR_BASE + 9 * j + f) as u32
}

/// Value reference of a parameter by name.
pub fn param_vr(name: &str) -> u32 {
    PARAMS
        .iter()
        .position(|p| *p == name)
        .unwrap_or_else(|| panic!("no parameter {name}")) as u32
}

/// The parameters in value-reference order (the README's "The controller FMU", and the Kalman kind's two noise
/// parameters after K2).
pub const PARAMS: [&str; 20] = [
    "formation",
    "use_observer",
    "observer_integrator",
    "observer_kind",
    "K",
    "Kp",
    "omega0",
    "K1",
    "K2",
    "ekf_position_noise",
    "ekf_accel_noise",
    "gain_schedule",
    "schedule_slope",
    "schedule_offset",
    "depth_setpoint",
    "depth_kp",
    "depth_ki",
    "elevator_limit",
    "thrust",
    "turn_rate_limit",
];
pub const OWN: [&str; 6] = ["x", "y", "course", "speed", "turn_rate", "depth"];
pub const OUT: [&str; 6] = [
    "turn_rate_cmd",
    "steer_cmd",
    "elevator_cmd",
    "thrust_cmd",
    "order_estimate",
    "K_effective",
];
pub const NBR: [&str; 9] = [
    "x",
    "y",
    "course",
    "valid",
    "rel_course",
    "est_x",
    "est_y",
    "est_s",
    "est_v",
];

/// What a value reference addresses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Var {
    Param(usize),
    Own(usize),
    Out(usize),
    /// Neighbour j (0-based), field 0..4 of NBR (inputs).
    NbrIn(usize, usize),
    /// Neighbour j (0-based), field 4..9 of NBR (outputs).
    NbrOut(usize, usize),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Val {
    pub fn ty(self) -> Ty {
        match self {
            Val::Real(_) => Ty::Real,
            Val::Integer(_) => Ty::Integer,
            Val::Boolean(_) => Ty::Boolean,
        }
    }
}

pub fn var(vr: u32) -> Option<Var> {
    let i = vr as usize;
    Some(match i {
        _ if i < OWN_BASE => Var::Param(i),
        _ if i < OUT_BASE => Var::Own(i - OWN_BASE),
        _ if i < NBR_BASE => Var::Out(i - OUT_BASE),
        _ if vr < N_VARS => {
            let (j, f) = ((i - NBR_BASE) / 9, (i - NBR_BASE) % 9);
            if f < 4 {
                Var::NbrIn(j, f)
            } else {
                Var::NbrOut(j, f)
            }
        }
        _ => return None,
    })
}

pub fn name(v: Var) -> String {
    match v {
        Var::Param(p) => PARAMS[p].into(),
        Var::Own(o) => OWN[o].into(),
        Var::Out(o) => OUT[o].into(),
        Var::NbrIn(j, f) | Var::NbrOut(j, f) => format!("nbr[{}].{}", j + 1, NBR[f]),
    }
}

pub fn ty(v: Var) -> Ty {
    match v {
        Var::Param(p) => match PARAMS[p] {
            "formation" | "observer_integrator" | "observer_kind" => Ty::Integer,
            "use_observer" | "gain_schedule" => Ty::Boolean,
            _ => Ty::Real,
        },
        Var::NbrIn(_, 3) => Ty::Boolean,
        _ => Ty::Real,
    }
}

/// Structural parameters (Integer and Boolean) are fixed, the real gains tunable.
pub fn fixed(p: usize) -> bool {
    ty(Var::Param(p)) != Ty::Real
}

pub fn param_get(p: &Params, i: usize) -> Val {
    match PARAMS[i] {
        "formation" => Val::Integer(p.formation as i32),
        "use_observer" => Val::Boolean(p.use_observer),
        "observer_integrator" => Val::Integer(p.observer_integrator as i32),
        "observer_kind" => Val::Integer(p.observer_kind as i32),
        "gain_schedule" => Val::Boolean(p.gain_schedule),
        _ => Val::Real(*real_param(&mut p.clone(), i)),
    }
}

pub fn real_param(p: &mut Params, i: usize) -> &mut f64 {
    match PARAMS[i] {
        "K" => &mut p.k,
        "Kp" => &mut p.kp,
        "omega0" => &mut p.omega0,
        "K1" => &mut p.k1,
        "K2" => &mut p.k2,
        "ekf_position_noise" => &mut p.ekf_position_noise,
        "ekf_accel_noise" => &mut p.ekf_accel_noise,
        "schedule_slope" => &mut p.schedule_slope,
        "schedule_offset" => &mut p.schedule_offset,
        "depth_setpoint" => &mut p.depth_setpoint,
        "depth_kp" => &mut p.depth_kp,
        "depth_ki" => &mut p.depth_ki,
        "elevator_limit" => &mut p.elevator_limit,
        "thrust" => &mut p.thrust,
        "turn_rate_limit" => &mut p.turn_rate_limit,
        other => unreachable!("parameter {other} is not Real"),
    }
}

pub fn param_set(p: &mut Params, i: usize, v: Val) -> Result<(), ()> {
    match (PARAMS[i], v) {
        ("formation", Val::Integer(c)) => {
            p.formation = match c {
                1 => Formation::Parallel,
                2 => Formation::Circular,
                _ => return Err(()),
            }
        }
        ("observer_integrator", Val::Integer(c)) => {
            p.observer_integrator = match c {
                1 => ObserverIntegrator::Euler,
                2 => ObserverIntegrator::Exact,
                _ => return Err(()),
            }
        }
        ("observer_kind", Val::Integer(c)) => {
            p.observer_kind = match c {
                1 => ObserverKind::Thesis,
                2 => ObserverKind::OwnTurnFeedForward,
                3 => ObserverKind::Ekf,
                _ => return Err(()),
            }
        }
        ("use_observer", Val::Boolean(b)) => p.use_observer = b,
        ("gain_schedule", Val::Boolean(b)) => p.gain_schedule = b,
        (_, Val::Real(x)) => *real_param(p, i) = x,
        _ => unreachable!("types checked by the caller"),
    }
    Ok(())
}

/// The outputs in value-reference order: six scalars, then five per neighbour.
pub fn flatten(o: &Outputs) -> Vec<f64> {
    let mut v = vec![
        o.turn_rate_cmd,
        o.steer_cmd,
        o.elevator_cmd,
        o.thrust_cmd,
        o.order_estimate,
        o.k_effective,
    ];
    for n in &o.neighbours {
        v.extend([n.rel_course, n.est_x, n.est_y, n.est_s, n.est_v]);
    }
    v
}

/// The value references of all outputs, in order.
pub fn output_vrs() -> Vec<u32> {
    (0..N_VARS)
        .filter(|&vr| matches!(var(vr), Some(Var::Out(_) | Var::NbrOut(..))))
        .collect()
}
