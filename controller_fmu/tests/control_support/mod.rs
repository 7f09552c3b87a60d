//! Helpers shared by the control_* integration tests.
#![allow(dead_code)]
pub mod particles;
use controller_fmu::control::{
    Controller, Formation, Inputs, NeighbourInputs, NeighbourOutputs, ObserverIntegrator,
    ObserverKind, OwnInputs, Params,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

pub fn own(x: f64, y: f64, course: f64, speed: f64, turn_rate: f64) -> OwnInputs {
    OwnInputs {
        x,
        y,
        course,
        speed,
        turn_rate,
        depth: 2.0,
    }
}

pub fn nbr(x: f64, y: f64, course: f64) -> NeighbourInputs {
    NeighbourInputs {
        x,
        y,
        course,
        valid: true,
    }
}

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

pub fn all_configs() -> Vec<Params> {
    let mut configs = Vec::new();
    for formation in [Formation::Parallel, Formation::Circular] {
        for use_observer in [false, true] {
            for kind in [ObserverKind::Thesis, ObserverKind::OwnTurnFeedForward] {
                for integrator in [ObserverIntegrator::Euler, ObserverIntegrator::Exact] {
                    configs.push(Params {
                        formation,
                        use_observer,
                        observer_kind: kind,
                        observer_integrator: integrator,
                        k: if formation == Formation::Circular {
                            1.0
                        } else {
                            -1.0
                        },
                        gain_schedule: formation == Formation::Parallel && use_observer,
                        ..Params::default()
                    });
                }
            }
        }
    }
    configs
}

pub fn random_inputs(rng: &mut ChaCha8Rng, n: usize) -> Vec<Inputs> {
    // A random walk of samples, so the observers advance over varied motion.
    let mut own_state = own(
        rng.random_range(-5.0..5.0),
        rng.random_range(-5.0..5.0),
        0.3,
        1.0,
        0.0,
    );
    let mut nbrs: Vec<NeighbourInputs> = (0..n)
        .map(|_| {
            nbr(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-PI..PI),
            )
        })
        .collect();
    let mut samples = Vec::new();
    for step in 0..30 {
        own_state.turn_rate = rng.random_range(-0.5..0.5);
        own_state.speed = rng.random_range(0.8..1.2);
        own_state.course += 0.05 * own_state.turn_rate;
        own_state.x += 0.05 * own_state.speed * own_state.course.cos();
        own_state.y += 0.05 * own_state.speed * own_state.course.sin();
        own_state.depth = 2.0 + rng.random_range(-0.5..0.5);
        for (j, nb) in nbrs.iter_mut().enumerate() {
            nb.course += rng.random_range(-0.05..0.05);
            nb.x += 0.05 * nb.course.cos();
            nb.y += 0.05 * nb.course.sin();
            nb.valid = !(j == 1 && (10..14).contains(&step));
        }
        samples.push(Inputs {
            own: own_state,
            neighbours: nbrs.clone(),
        });
    }
    samples
}

/// A vehicle moving on a circle (turn_rate != 0) or a line, at constant speed: position,
/// course, velocity at time t, in closed form.
#[derive(Clone, Copy)]
pub struct Track {
    pub x0: f64,
    pub y0: f64,
    pub course0: f64,
    pub speed: f64,
    pub turn_rate: f64,
}

/// The scene of the distance-lag tests (docs/design.md, "The observer's lag"; section 4.3.2): the observer circles at
/// 0.25 rad/s at unit speed (radius 4 m); two neighbours move on straight lines at 0.2 m/s, one
/// passing near (about 4 m), one about 25 m away.
pub fn turning_observer_scene() -> (Track, [Track; 2]) {
    let observer = Track {
        x0: 0.0,
        y0: 0.0,
        course0: 0.0,
        speed: 1.0,
        turn_rate: 0.25,
    };
    let near = Track {
        x0: 1.0,
        y0: 4.0,
        course0: -0.3,
        speed: 0.2,
        turn_rate: 0.0,
    };
    let far = Track {
        x0: 25.0,
        y0: 4.0,
        course0: 0.3,
        speed: 0.2,
        turn_rate: 0.0,
    };
    (observer, [near, far])
}

impl Track {
    pub fn course(&self, t: f64) -> f64 {
        self.course0 + self.turn_rate * t
    }
    pub fn position(&self, t: f64) -> [f64; 2] {
        let c = self.course(t);
        if self.turn_rate == 0.0 {
            [
                self.x0 + self.speed * t * c.cos(),
                self.y0 + self.speed * t * c.sin(),
            ]
        } else {
            let r = self.speed / self.turn_rate;
            [
                self.x0 + r * (c.sin() - self.course0.sin()),
                self.y0 - r * (c.cos() - self.course0.cos()),
            ]
        }
    }
    pub fn velocity(&self, t: f64) -> [f64; 2] {
        let c = self.course(t);
        [self.speed * c.cos(), self.speed * c.sin()]
    }
    pub fn own_inputs(&self, t: f64) -> OwnInputs {
        let p = self.position(t);
        OwnInputs {
            x: p[0],
            y: p[1],
            course: self.course(t),
            speed: self.speed,
            turn_rate: self.turn_rate,
            depth: 0.0,
        }
    }
    pub fn neighbour_inputs(&self, t: f64) -> NeighbourInputs {
        let p = self.position(t);
        NeighbourInputs {
            x: p[0],
            y: p[1],
            course: self.course(t),
            valid: true,
        }
    }
}

/// The true relative position of j and its path-frame velocity in B_k, from (3.2)-(3.5)
/// written independently: r_B = R(-theta_k)(r_j - r_k), v_B = R(-theta_k)(v_j - v_k) - omega_k
/// z x r_B.
pub fn truth(observer: &Track, neighbour: &Track, t: f64) -> [f64; 4] {
    let (pk, pj) = (observer.position(t), neighbour.position(t));
    let (vk, vj) = (observer.velocity(t), neighbour.velocity(t));
    let th = observer.course(t);
    let rot = |v: [f64; 2]| {
        [
            th.cos() * v[0] + th.sin() * v[1],
            -th.sin() * v[0] + th.cos() * v[1],
        ]
    };
    let r = rot([pj[0] - pk[0], pj[1] - pk[1]]);
    let w = rot([vj[0] - vk[0], vj[1] - vk[1]]);
    let om = observer.turn_rate;
    [r[0], r[1], w[0] + om * r[1], w[1] - om * r[0]]
}

pub fn estimate(n: &NeighbourOutputs) -> [f64; 4] {
    [n.est_x, n.est_y, n.est_s, n.est_v]
}

/// Run one observing vehicle against some neighbours; return, per neighbour, the largest
/// estimate error of the velocity (est_s, est_v) and of the position and of the relative
/// course over the samples after `settle` seconds.
pub fn run_observer(
    params: Params,
    observer: Track,
    neighbours: &[Track],
    h: f64,
    t_end: f64,
    settle: f64,
) -> Vec<[f64; 3]> {
    let mut c = Controller::new(params, neighbours.len()).unwrap();
    let mut worst = vec![[0.0f64; 3]; neighbours.len()];
    let steps = (t_end / h).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * h;
        let inputs = Inputs {
            own: observer.own_inputs(t),
            neighbours: neighbours.iter().map(|nb| nb.neighbour_inputs(t)).collect(),
        };
        let out = c.step(t, &inputs);
        if t < settle {
            continue;
        }
        for (j, nb) in neighbours.iter().enumerate() {
            let est = estimate(&out.neighbours[j]);
            let tru = truth(&observer, nb, t);
            let vel_err = (est[2] - tru[2]).hypot(est[3] - tru[3]);
            let pos_err = (est[0] - tru[0]).hypot(est[1] - tru[1]);
            let course_true = nb.course(t) - observer.course(t);
            let d =
                (out.neighbours[j].rel_course - course_true).rem_euclid(2.0 * std::f64::consts::PI);
            let course_err = d.min(2.0 * std::f64::consts::PI - d);
            let w = &mut worst[j];
            // NaN-propagating maximum: a diverged estimate must show as a failure.
            for (slot, e) in w.iter_mut().zip([vel_err, pos_err, course_err]) {
                *slot = if e.is_nan() || slot.is_nan() {
                    f64::NAN
                } else {
                    slot.max(e)
                };
            }
        }
    }
    worst
}

pub fn observer_params(kind: ObserverKind, integrator: ObserverIntegrator, k2: f64) -> Params {
    Params {
        use_observer: true,
        observer_kind: kind,
        observer_integrator: integrator,
        k2,
        ..Params::default()
    }
}
