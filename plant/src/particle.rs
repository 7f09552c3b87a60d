//! The planar self-propelled particle models of chapter 2, for N vehicles.
//!
//! - First-order steering (2.1): x' = s cos(course), y' = s sin(course), course' = nu.
//! - Second-order steering (2.5): the same with course' = omega, omega' = u.
//!
//! The theory uses unit speed (s = 1); `speed` generalises it. The control of each vehicle is
//! held constant over a step (zero-order hold, as a sampled controller delivers it) and the
//! step is one classical fourth-order Runge-Kutta step. Courses are not wrapped, so they stay
//! continuous over many turns.

/// One particle's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParticleState {
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Direction of the velocity from x toward y, rad (not wrapped).
    pub course: f64,
    /// course' , rad/s. For the first-order model: the turn rate of the last step's control.
    pub turn_rate: f64,
}

/// Which steering model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SteeringOrder {
    /// (2.1): the control is the turn rate nu_k.
    First,
    /// (2.5): the control is the turn acceleration u_k = d omega_k / dt.
    Second,
}

/// N particles with a common speed.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleFleet {
    /// Which steering model every particle follows.
    pub order: SteeringOrder,
    /// Speed s, m/s (1 in the theory).
    pub speed: f64,
    /// One state per particle.
    pub states: Vec<ParticleState>,
}

impl ParticleFleet {
    /// Particles of steering model `order` at common `speed` (m/s), starting at `states`.
    pub fn new(order: SteeringOrder, speed: f64, states: Vec<ParticleState>) -> Self {
        Self {
            order,
            speed,
            states,
        }
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether there is no particle.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// One classical RK4 step of length dt with `control[k]` held over the step:
    /// first order: control = nu_k (turn rate, (2.1)); second order: control = u_k = d omega/dt
    /// (2.5). A vehicle without an entry in `control` gets 0.
    pub fn step(&mut self, dt: f64, control: &[f64]) {
        let speed = self.speed;
        let order = self.order;
        for (k, state) in self.states.iter_mut().enumerate() {
            let c = control.get(k).copied().unwrap_or(0.0);
            *state = rk4(order, speed, *state, c, dt);
        }
    }
}

/// [x, y, course, turn_rate].
type Vector = [f64; 4];

fn derivative(order: SteeringOrder, speed: f64, z: Vector, control: f64) -> Vector {
    let (s, c) = z[2].sin_cos();
    match order {
        SteeringOrder::First => [speed * c, speed * s, control, 0.0],
        SteeringOrder::Second => [speed * c, speed * s, z[3], control],
    }
}

fn rk4(
    order: SteeringOrder,
    speed: f64,
    state: ParticleState,
    control: f64,
    dt: f64,
) -> ParticleState {
    let z = [state.x, state.y, state.course, state.turn_rate];
    let add = |a: Vector, b: Vector, h: f64| {
        [
            a[0] + h * b[0],
            a[1] + h * b[1],
            a[2] + h * b[2],
            a[3] + h * b[3],
        ]
    };
    let k1 = derivative(order, speed, z, control);
    let k2 = derivative(order, speed, add(z, k1, dt / 2.0), control);
    let k3 = derivative(order, speed, add(z, k2, dt / 2.0), control);
    let k4 = derivative(order, speed, add(z, k3, dt), control);
    let mut next = [0.0; 4];
    for i in 0..4 {
        next[i] = z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    ParticleState {
        x: next[0],
        y: next[1],
        course: next[2],
        turn_rate: match order {
            SteeringOrder::First => control,
            SteeringOrder::Second => next[3],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// First order, constant nu: a circle of radius s/nu, known in closed form.
    #[test]
    fn first_order_constant_turn_rate_is_a_circle() {
        let (speed, nu, t_end) = (1.5, 0.4, 20.0);
        let start = ParticleState {
            x: 1.0,
            y: -2.0,
            course: 0.3,
            turn_rate: 0.0,
        };
        let mut fleet = ParticleFleet::new(SteeringOrder::First, speed, vec![start]);
        let dt = 0.01;
        for _ in 0..2000 {
            fleet.step(dt, &[nu]);
        }
        let c = start.course + nu * t_end;
        let x = start.x + speed / nu * (c.sin() - start.course.sin());
        let y = start.y - speed / nu * (c.cos() - start.course.cos());
        let s = fleet.states[0];
        assert!((s.course - c).abs() < 1e-12);
        assert!(
            (s.x - x).abs() < 1e-9 && (s.y - y).abs() < 1e-9,
            "{s:?} vs {x} {y}"
        );
        assert_eq!(s.turn_rate, nu);
    }

    /// Second order, constant u: omega and course are polynomials of degree 1 and 2, which
    /// RK4 integrates exactly; the position converges at fourth order against a fine
    /// reference (the error ratio for halved steps is near 16).
    #[test]
    fn second_order_constant_acceleration() {
        let start = ParticleState {
            x: 0.0,
            y: 0.0,
            course: -1.0,
            turn_rate: 0.2,
        };
        let u = 0.05;
        let run = |dt: f64, steps: usize| {
            let mut fleet = ParticleFleet::new(SteeringOrder::Second, 1.0, vec![start]);
            for _ in 0..steps {
                fleet.step(dt, &[u]);
            }
            fleet.states[0]
        };
        let t = 10.0;
        let coarse = run(0.1, 100);
        let half = run(0.05, 200);
        let fine = run(0.001, 10_000);
        let omega = start.turn_rate + u * t;
        let course = start.course + start.turn_rate * t + 0.5 * u * t * t;
        assert!((fine.turn_rate - omega).abs() < 1e-12);
        assert!((fine.course - course).abs() < 1e-11);
        let err = |s: ParticleState| (s.x - fine.x).hypot(s.y - fine.y);
        let ratio = err(coarse) / err(half);
        assert!(ratio > 14.0 && ratio < 18.0, "ratio {ratio}");
        // Zero control: a circle of radius 1/omega.
        let mut fleet = ParticleFleet::new(SteeringOrder::Second, 1.0, vec![start]);
        for _ in 0..1000 {
            fleet.step(0.01, &[0.0]);
        }
        let c = start.course + start.turn_rate * 10.0;
        let x = (c.sin() - start.course.sin()) / start.turn_rate;
        let y = -(c.cos() - start.course.cos()) / start.turn_rate;
        assert!((fleet.states[0].x - x).abs() < 1e-9 && (fleet.states[0].y - y).abs() < 1e-9);
    }

    #[test]
    fn missing_control_is_zero_and_vehicles_are_independent() {
        let a = ParticleState {
            x: 0.0,
            y: 0.0,
            course: 0.0,
            turn_rate: 0.0,
        };
        let mut fleet = ParticleFleet::new(SteeringOrder::Second, 2.0, vec![a, a]);
        fleet.step(0.5, &[1.0]);
        assert_eq!(fleet.len(), 2);
        assert_eq!(fleet.states[1], ParticleState { x: 1.0, ..a });
        assert!((fleet.states[0].turn_rate - 0.5).abs() < 1e-15);
    }
}
