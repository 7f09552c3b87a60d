//! The open-water fast path: rapier's rigid-body step without the pipeline around it.
//!
//! With no contact to solve, one `PhysicsWorld::step` of a free dynamic body reduces to a short
//! per-body loop, but the pipeline still pays for its broad phase, narrow phase, islands and
//! solver setup every step (a fixed cost several times that of the loop for a few bodies).
//! [`advance_body`] runs that loop itself, on the body held in the world's `RigidBodySet`,
//! operation for operation as rapier 0.36's staged solver does it for a body no constraint
//! touches, so the trajectory is the same to the bit:
//!
//! 1. the effective force and torque from the user force (`RigidBodyForces::
//!    compute_effective_force_and_torque`, world gravity included);
//! 2. the per-substep velocity increments `F m^-1 h` and `I_world^-1 tau h` with the substep
//!    `h = dt / num_solver_iterations` and the world inertia of the start of the step (rapier
//!    computes them once, before the substeps);
//! 3. per substep: the increment added to the velocities; the gyroscopic correction of the
//!    angular velocity at the substep's attitude; the solver's speed caps (linear speed, and
//!    the angular speed that keeps a step's rotation under 45 degrees unless the body allows
//!    fast rotation); the linearised pose update (`q <- normalize((1, h omega / 2) q)`,
//!    `x <- x + h v`);
//! 4. the velocity damping of the write-back and the new pose, whose world mass properties
//!    `set_position` updates as the end of rapier's step does.
//!
//! The constraint passes between those stages do nothing to a body without contacts or joints,
//! so they are left out. Two of rapier's functions are crate-private and restated here with
//! their operations in their order: the linearised pose update, and the gyroscopic correction
//! at a given attitude (`RigidBody::angvel_with_gyroscopic_forces` is the same formula at the
//! body's own pose, which would mean moving the body, and so recomputing its world inertia,
//! at every substep: a sixth of the step's instructions). Tests compare this path with
//! `PhysicsWorld::step` with `==` on every state component.

use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;

/// rapier's cap on the rotation of one step of a body without fast rotation (its solver's
/// `MAX_ROTATION`).
const MAX_ROTATION: Real = std::f64::consts::FRAC_PI_4;

/// Advances one free dynamic body by `params.dt` as `PhysicsWorld::step` would with world
/// gravity `gravity` and nothing touching it. Returns false, and leaves the body as it was, when
/// the new state is not finite (rapier would quarantine the body).
pub(super) fn advance_body(
    rb: &mut RigidBody,
    params: &IntegrationParameters,
    gravity: DVec3,
) -> bool {
    debug_assert!(
        rb.is_dynamic()
            && !rb.is_sleeping()
            && rb.additional_solver_iterations() == 0
            && rb.additional_pgs_iterations() == 0,
        "the fast path covers awake dynamic bodies without extra solver iterations"
    );
    let substeps = params.num_solver_iterations;
    let h = params.dt / substeps as Real;

    // 1. and 2.: the increments, from the start-of-step mass properties.
    let mprops = rb.mass_properties();
    let mut forces = RigidBodyForces {
        user_force: rb.user_force(),
        user_torque: rb.user_torque(),
        gravity_scale: rb.gravity_scale(),
        gyroscopic_forces_enabled: rb.gyroscopic_forces_enabled(),
        ..Default::default()
    };
    forces.compute_effective_force_and_torque(gravity, mprops.effective_mass());
    let linear_increment = forces.force * mprops.effective_inv_mass * h;
    let angular_increment = mprops.effective_world_inv_inertia * forces.torque * h;
    let local_com = mprops.local_mprops.local_com;
    let gyroscopic = forces.gyroscopic_forces_enabled;
    let principal_frame = mprops.local_mprops.principal_inertia_local_frame;
    let principal_inertia = mprops.local_mprops.principal_inertia();
    let inv_principal_inertia = mprops.local_mprops.inv_principal_inertia;

    let start = *rb.position();
    let start_vels = *rb.vels();
    let com_pose = start.prepend_translation(local_com);
    let mut rotation = com_pose.rotation;
    let mut translation = com_pose.translation;
    let mut linvel = start_vels.linvel;
    let mut angvel = start_vels.angvel;

    let max_linear = params.max_linear_velocity();
    let max_angular = MAX_ROTATION * params.inv_dt();
    let fast_rotation = rb.is_fast_rotation_allowed();

    // 3.: the substeps.
    for _ in 0..substeps {
        linvel += linear_increment;
        angvel += angular_increment;
        if gyroscopic {
            // At the attitude integrated by the previous substep.
            angvel = gyroscopic_corrected(
                angvel,
                rotation * principal_frame,
                principal_inertia,
                inv_principal_inertia,
                h,
            );
        }
        if max_linear != Real::MAX {
            let n = linvel.length();
            if n > max_linear {
                linvel *= max_linear / n;
            }
        }
        if !fast_rotation {
            let n = angvel.length();
            if n > max_angular {
                angvel *= max_angular / n;
            }
        }
        let half_angle = angvel * (h * 0.5);
        let id_plus_half_angle = Rotation::from_xyzw(half_angle.x, half_angle.y, half_angle.z, 1.0);
        rotation = (id_plus_half_angle * rotation).normalize();
        translation += linvel * h;
    }

    // 4.: the write-back.
    let damping = RigidBodyDamping {
        linear_damping: rb.linear_damping(),
        angular_damping: rb.angular_damping(),
    };
    let vels = RigidBodyVelocity { linvel, angvel }.apply_damping(params.dt, &damping);
    let pose = Pose::from_parts(translation, rotation).prepend_translation(-local_com);
    if !(pose.translation.is_finite() && pose.rotation.is_finite() && vels.is_finite()) {
        set_pose_exact(rb, start);
        set_vels_exact(rb, start_vels);
        return false;
    }
    set_pose_exact(rb, pose);
    set_vels_exact(rb, vels);
    true
}

/// One explicit gyroscopic correction of the world angular velocity `angvel` that keeps the
/// angular momentum's magnitude, in the world principal frame `principal_axes`: rapier's
/// `gyroscopic_corrected_angvel`, operation for operation.
fn gyroscopic_corrected(
    angvel: DVec3,
    principal_axes: Rotation,
    principal_inertia: DVec3,
    inv_principal_inertia: DVec3,
    dt: Real,
) -> DVec3 {
    let w = principal_axes.inverse() * angvel;
    let curr_momentum = principal_inertia * w;
    let explicit_gyro_momentum = -w.cross(curr_momentum) * dt;
    let total_momentum = curr_momentum + explicit_gyro_momentum;
    let total_momentum_sqnorm = total_momentum.length_squared();
    if total_momentum_sqnorm != 0.0 {
        let capped_momentum =
            total_momentum * (curr_momentum.length_squared() / total_momentum_sqnorm).sqrt();
        principal_axes * (inv_principal_inertia * capped_momentum)
    } else {
        angvel
    }
}

// rapier's setters skip a value equal (`==`) to the one held, so a zero whose sign changed would
// keep its old sign; the setters below write every bit (through a NaN when only a zero's sign
// differs). The sign of a zero shows in `atan2` (a course at rest) and must follow rapier's.

fn bits(v: DVec3) -> [u64; 3] {
    v.to_array().map(f64::to_bits)
}

fn quat_bits(q: Rotation) -> [u64; 4] {
    q.to_array().map(f64::to_bits)
}

fn set_angvel_exact(rb: &mut RigidBody, angvel: DVec3) {
    if bits(rb.angvel()) != bits(angvel) {
        if rb.angvel() == angvel {
            rb.set_angvel(DVec3::NAN, false);
        }
        rb.set_angvel(angvel, false);
    }
}

fn set_pose_exact(rb: &mut RigidBody, pose: Pose) {
    let held = *rb.position();
    if bits(held.translation) != bits(pose.translation)
        || quat_bits(held.rotation) != quat_bits(pose.rotation)
    {
        if held == pose {
            rb.set_position(Pose::from_parts(DVec3::NAN, Rotation::NAN), false);
        }
        rb.set_position(pose, false);
    }
}

fn set_vels_exact(rb: &mut RigidBody, vels: RigidBodyVelocity<Real>) {
    let held = *rb.vels();
    if bits(held.linvel) != bits(vels.linvel) {
        if held.linvel == vels.linvel {
            rb.set_linvel(DVec3::NAN, false);
        }
        rb.set_linvel(vels.linvel, false);
    }
    set_angvel_exact(rb, vels.angvel);
}
