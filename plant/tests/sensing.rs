//! Motion capture (section 5.2) and virtual vehicles (section 5.3.1).
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

use plant::mocap::{MocapConfig, MotionCapture};
use plant::state::wrap_angle;
use plant::virtual_vehicle::VirtualVehicle;

const CIRCLE: VirtualVehicle = VirtualVehicle::Circle {
    center_x: 1.0,
    center_y: -2.0,
    radius: 2.5,
    speed: 1.25,
    phase0: 0.3,
    turn_rate_sign: 1.0,
};

#[test]
fn virtual_vehicles_move_as_scripted() {
    // Circle: velocity = derivative of position, course rate = turn rate = v / R.
    for sign in [1.0, -1.0] {
        let c = match CIRCLE {
            VirtualVehicle::Circle {
                center_x,
                center_y,
                radius,
                speed,
                phase0,
                ..
            } => VirtualVehicle::Circle {
                center_x,
                center_y,
                radius,
                speed,
                phase0,
                turn_rate_sign: sign,
            },
            other => other,
        };
        let h = 1e-5;
        for t in [0.0, 1.7, 12.3] {
            let (a, s, b) = (c.state_at(t - h), c.state_at(t), c.state_at(t + h));
            let (vx, vy) = ((b.x - a.x) / (2.0 * h), (b.y - a.y) / (2.0 * h));
            assert!((vx.hypot(vy) - 1.25).abs() < 1e-6);
            assert!(wrap_angle(vy.atan2(vx) - s.course).abs() < 1e-6);
            assert!((wrap_angle(b.course - a.course) / (2.0 * h) - s.turn_rate).abs() < 1e-5);
            assert!((s.turn_rate - sign * 0.5).abs() < 1e-12);
            assert!(((s.x - 1.0).hypot(s.y + 2.0) - 2.5).abs() < 1e-12);
        }
    }
    let line = VirtualVehicle::Straight {
        x0: -3.0,
        y0: 1.0,
        course: 0.0,
        speed: 0.8,
    };
    let s = line.state_at(10.0);
    assert_eq!(
        (s.x, s.y, s.course, s.speed, s.turn_rate),
        (5.0, 1.0, 0.0, 0.8, 0.0)
    );
}

#[test]
fn differencing_recovers_course_speed_and_turn_rate_of_a_circle() {
    let mut mocap = MotionCapture::new(MocapConfig::default(), 1, 1);
    let mut valid = Vec::new();
    for n in 0..200 {
        let t = n as f64 * 0.05;
        let truth = CIRCLE.state_at(t).to_vehicle_state(2.0);
        let m = mocap.measure(t, &[truth])[0];
        if n < 2 {
            assert!(!m.valid, "sample {n} cannot have a turn rate yet");
            continue;
        }
        assert!(m.valid);
        // The chord direction is the tangent at the mid-time, exactly, on a circle.
        let mid = CIRCLE.state_at(t - 0.025);
        assert!(wrap_angle(m.course - mid.course).abs() < 1e-9);
        // Chord length / dt = 2 R sin(w dt / 2) / dt.
        let chord_speed = 2.0 * 2.5 * (0.5 * 0.5 * 0.05_f64).sin() / 0.05;
        assert!((m.speed - chord_speed).abs() < 1e-9);
        assert!((m.turn_rate - 0.5).abs() < 1e-9);
        assert_eq!(
            (m.x, m.y, m.depth),
            (truth.position[0], truth.position[1], 2.0)
        );
        valid.push(m);
    }
    assert_eq!(valid.len(), 198);
}

#[test]
fn noise_has_the_configured_spread() {
    let config = MocapConfig {
        position_noise_std: 0.01,
        attitude_noise_std: 0.02,
        ..Default::default()
    };
    let mut mocap = MotionCapture::new(config, 2, 42);
    let truth = CIRCLE.state_at(0.0).to_vehicle_state(2.0);
    let (mut sx, mut sy) = (0.0, 0.0);
    let n = 20000;
    for i in 0..n {
        let m = mocap.measure(i as f64 * 0.05, &[truth, truth]);
        sx += (m[0].x - truth.position[0]).powi(2);
        sy += wrap_angle(m[1].yaw - truth.yaw).powi(2);
    }
    let (std_x, std_yaw) = ((sx / n as f64).sqrt(), (sy / n as f64).sqrt());
    println!("position noise std {std_x:.5} m, yaw noise std {std_yaw:.5} rad");
    assert!((std_x - 0.01).abs() < 0.0003);
    assert!((std_yaw - 0.02).abs() < 0.0006);
}

#[test]
fn dropouts_have_the_configured_rate_and_mean_duration() {
    let config = MocapConfig {
        dropout_probability: 0.02,
        dropout_mean_duration: 0.5,
        ..Default::default()
    };
    let mut mocap = MotionCapture::new(config, 1, 3);
    let dt = 0.05;
    let (mut episodes, mut lost_samples, mut in_dropout) = (0u32, 0u32, false);
    let n = 200_000;
    for i in 0..n {
        let t = i as f64 * dt;
        let m = mocap.measure(t, &[CIRCLE.state_at(t).to_vehicle_state(2.0)])[0];
        // With differencing, the two samples after a loss are also invalid until the turn rate
        // exists; count only tracking losses: an invalid sample with no new position.
        let lost = !m.valid && i > 2 && !(m.x == CIRCLE.state_at(t).x);
        if lost && !in_dropout {
            episodes += 1;
        }
        in_dropout = lost;
        lost_samples += lost as u32;
    }
    let samples_per_episode = lost_samples as f64 / episodes as f64;
    // A loss lasts ceil(D / dt) samples with D ~ Exp(mean 0.5): on average
    // 1 / (1 - exp(-dt / 0.5)) = 10.5 samples (2 % more here, because a loss that starts at
    // the very sample the previous one ends is counted as one). Episodes start with
    // probability 0.02 per tracked sample.
    let expected_len = 1.0 / (1.0 - (-dt / 0.5_f64).exp());
    let tracked = (n as u32 - lost_samples) as f64;
    let rate = episodes as f64 / tracked;
    println!("{episodes} episodes, {samples_per_episode:.2} samples each (expected {expected_len:.2}), start rate {rate:.4}");
    assert!((samples_per_episode - expected_len).abs() < 0.05 * expected_len);
    assert!((rate - 0.02).abs() < 0.002);
}

#[test]
fn differencing_spans_a_tracking_loss_and_ideal_mode_uses_the_truth() {
    // Ideal mode: the truth's course and speed, valid from the first sample.
    let config = MocapConfig {
        derived: false,
        ..Default::default()
    };
    let mut mocap = MotionCapture::new(config, 1, 0);
    let s = CIRCLE.state_at(1.0);
    let m = mocap.measure(1.0, &[s.to_vehicle_state(0.5)])[0];
    assert!(m.valid);
    assert_eq!((m.course, m.speed, m.turn_rate), (s.course, s.speed, 0.5));
    // A certain loss: every sample drops out, none valid.
    let config = MocapConfig {
        dropout_probability: 1.0,
        ..Default::default()
    };
    let mut mocap = MotionCapture::new(config, 1, 0);
    assert!((0..10).all(|i| !mocap.measure(i as f64, &[s.to_vehicle_state(0.5)])[0].valid));
    assert!(MotionCapture::try_new(
        MocapConfig {
            dropout_probability: 1.5,
            ..Default::default()
        },
        1,
        0
    )
    .is_err());
}
