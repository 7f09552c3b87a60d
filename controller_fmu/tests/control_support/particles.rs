//! The closed loop of five second-order particles (2.5) at unit speed, one controller per
//! particle sampled at 20 Hz with the steering command u_k = steer_cmd held over the
//! period, the particles integrated by RK4 at 10 ms. Random starts from fixed seeds:
//! positions uniform in [-5, 5]^2, courses uniform, zero turn rate. The order parameter, the
//! circle centres and the observer's errors are computed here from the true particle states,
//! independently of the controller.
use controller_fmu::control::{Controller, Inputs, NeighbourInputs, OwnInputs, Params};
use plant::particle::{ParticleFleet, ParticleState, SteeringOrder};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

pub const N: usize = 5;
pub const CONTROL_PERIOD: f64 = 0.05;
pub const SUBSTEPS: usize = 5;
pub const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// Time series of one run, one entry per control sample.
pub struct Run {
    pub times: Vec<f64>,
    /// |p_theta| of (2.7) from the true courses.
    pub order: Vec<f64>,
    /// max_k |c_k - mean(c)| from the true states and (2.3), m.
    pub centre_spread: Vec<f64>,
    /// max over all pairs of |estimated - true relative position| in B_k, m.
    pub position_error: Vec<f64>,
    /// max over all pairs of |estimated - true path-frame relative velocity| in B_k, m/s.
    pub velocity_error: Vec<f64>,
    /// max_k |omega_k|, rad/s.
    pub turn_rate: Vec<f64>,
}

pub fn start(seed: u64) -> Vec<ParticleState> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N)
        .map(|_| ParticleState {
            x: rng.random_range(-5.0..5.0),
            y: rng.random_range(-5.0..5.0),
            course: rng.random_range(-PI..PI),
            turn_rate: 0.0,
        })
        .collect()
}

pub fn order_parameter(states: &[ParticleState]) -> f64 {
    let (c, s) = states.iter().fold((0.0, 0.0), |(c, s), p| {
        (c + p.course.cos(), s + p.course.sin())
    });
    c.hypot(s) / states.len() as f64
}

/// (2.3): c_k = r_k + omega0^-1 [-sin, cos].
pub fn centre_spread(states: &[ParticleState], omega0: f64) -> f64 {
    let centres: Vec<[f64; 2]> = states
        .iter()
        .map(|p| [p.x - p.course.sin() / omega0, p.y + p.course.cos() / omega0])
        .collect();
    let n = centres.len() as f64;
    let mean = centres
        .iter()
        .fold([0.0, 0.0], |m, c| [m[0] + c[0] / n, m[1] + c[1] / n]);
    centres
        .iter()
        .map(|c| (c[0] - mean[0]).hypot(c[1] - mean[1]))
        .fold(0.0, f64::max)
}

/// True relative position and path-frame velocity of j in B_k (unit speed), from
/// (3.2)-(3.5).
pub fn truth(k: &ParticleState, j: &ParticleState) -> [f64; 4] {
    let (s, c) = k.course.sin_cos();
    let rot = |v: [f64; 2]| [c * v[0] + s * v[1], -s * v[0] + c * v[1]];
    let r = rot([j.x - k.x, j.y - k.y]);
    let w = rot([
        j.course.cos() - k.course.cos(),
        j.course.sin() - k.course.sin(),
    ]);
    [
        r[0],
        r[1],
        w[0] + k.turn_rate * r[1],
        w[1] - k.turn_rate * r[0],
    ]
}

pub fn simulate(params: &Params, states: Vec<ParticleState>, t_end: f64) -> Run {
    let mut fleet = ParticleFleet::new(SteeringOrder::Second, 1.0, states);
    let mut controllers: Vec<Controller> = (0..N)
        .map(|_| Controller::new(params.clone(), N - 1).unwrap())
        .collect();
    let mut run = Run {
        times: Vec::new(),
        order: Vec::new(),
        centre_spread: Vec::new(),
        position_error: Vec::new(),
        velocity_error: Vec::new(),
        turn_rate: Vec::new(),
    };
    let steps = (t_end / CONTROL_PERIOD).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * CONTROL_PERIOD;
        let states = fleet.states.clone();
        let mut steer = vec![0.0; N];
        let (mut pos_err, mut vel_err) = (0.0f64, 0.0f64);
        for (k, controller) in controllers.iter_mut().enumerate() {
            let me = &states[k];
            let others: Vec<usize> = (0..N).filter(|&j| j != k).collect();
            let inputs = Inputs {
                own: OwnInputs {
                    x: me.x,
                    y: me.y,
                    course: me.course,
                    speed: 1.0,
                    turn_rate: me.turn_rate,
                    depth: params.depth_setpoint,
                },
                neighbours: others
                    .iter()
                    .map(|&j| NeighbourInputs {
                        x: states[j].x,
                        y: states[j].y,
                        course: states[j].course,
                        valid: true,
                    })
                    .collect(),
            };
            let out = controller.step(t, &inputs);
            steer[k] = out.steer_cmd;
            if !params.use_observer {
                // The controller's |p_theta| from relative courses equals the truth.
                let truth = order_parameter(&states);
                assert!(
                    (out.order_estimate - truth).abs() < 1e-12,
                    "t {t}: |p| {truth}"
                );
            }
            for (slot, &j) in others.iter().enumerate() {
                let est = &out.neighbours[slot];
                let tru = truth(me, &states[j]);
                pos_err = pos_err.max((est.est_x - tru[0]).hypot(est.est_y - tru[1]));
                vel_err = vel_err.max((est.est_s - tru[2]).hypot(est.est_v - tru[3]));
            }
        }
        run.times.push(t);
        run.order.push(order_parameter(&states));
        run.centre_spread
            .push(centre_spread(&states, params.omega0));
        run.position_error.push(pos_err);
        run.velocity_error.push(vel_err);
        run.turn_rate
            .push(states.iter().map(|p| p.turn_rate.abs()).fold(0.0, f64::max));
        if n < steps {
            for _ in 0..SUBSTEPS {
                fleet.step(CONTROL_PERIOD / SUBSTEPS as f64, &steer);
            }
        }
    }
    run
}

/// The first sample time from which `ok` holds to the end of the run; None if it fails at
/// the last sample.
pub fn settling_time(times: &[f64], values: &[f64], ok: impl Fn(f64) -> bool) -> Option<f64> {
    let last_bad = values.iter().rposition(|&v| !ok(v));
    match last_bad {
        None => Some(times[0]),
        Some(i) if i + 1 < times.len() => Some(times[i + 1]),
        Some(_) => None,
    }
}
