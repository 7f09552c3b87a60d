//! One case of the plant bench alone, for an instruction count where wall times are too noisy
//! to decide (BENCHMARKS.md, "Plant"):
//!
//! ```sh
//! cargo build --release -p harness --example plant_step
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/plant_step fast 5 2000
//! ```
//!
//! Arguments: the case (`rk4`, `fast`, `pipeline` or `tank`), the number of vehicles and the
//! number of steps. Two counts with different step numbers give the instructions per step
//! without the set-up: (I(2 s) - I(s)) / s.
#![allow(clippy::unwrap_used, clippy::expect_used)] // an example may unwrap

use harness::bench::plant::{fleet_cost, rk4_cost, Case};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: plant_step rk4|fast|pipeline|tank VEHICLES STEPS";
    let [case, n, steps] = args.as_slice() else {
        anyhow::bail!(usage);
    };
    let n: usize = n.parse().map_err(|_| anyhow::anyhow!(usage))?;
    let steps: usize = steps.parse().map_err(|_| anyhow::anyhow!(usage))?;
    let seconds = if case == "rk4" {
        rk4_cost(n, steps)?
    } else {
        let case = Case::named(case).ok_or_else(|| anyhow::anyhow!(usage))?;
        fleet_cost(case, n, steps)?.0
    };
    println!("{case} N = {n}: {:.3} us per vehicle-step", seconds * 1e6);
    Ok(())
}
