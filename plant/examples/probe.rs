use plant::submarine::{ActuatorCommand, FleetBuilder, InitialState};
use plant::vehicle::VehicleParams;
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (thrust, rudder, elevator, secs) = (a[0], a[1], a[2], a[3]);
    let params = VehicleParams::albacore();
    let mut f = FleetBuilder::new(1.0 / 200.0)
        .vehicle(
            params.clone(),
            InitialState {
                position: [0.0, 0.0, 3.0],
                forward_speed: params.steady_speed(thrust),
                ..Default::default()
            },
        )
        .build()
        .unwrap();
    f.set_command(
        0,
        ActuatorCommand {
            thrust,
            rudder,
            elevator,
        },
    );
    let n = (secs * 200.0) as usize;
    for i in 0..n {
        f.step().unwrap();
        if (i + 1) % (n / 20) == 0 {
            let s = f.state(0);
            println!("t {:6.1} r {:+.4} p {:+.4} q {:+.4} roll {:+6.2} pitch {:+6.2} speed {:.3} depth {:7.2} slip {:+.2}", f.time(), s.body_rates[2], s.body_rates[0], s.body_rates[1], s.roll.to_degrees(), s.pitch.to_degrees(), s.speed, s.depth, s.sideslip.to_degrees());
        }
    }
}
