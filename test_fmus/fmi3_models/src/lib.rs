//! Small FMI 3.0 co-simulation FMUs of our own, for testing FMI 3.0 importers (the harness)
//! against fmpy without shipping anyone else's code:
//!
//! - `Feedthrough3`: Float64 (continuous and discrete), Int32 and Boolean inputs fed through
//!   to outputs, and a tunable Float64 parameter added to the continuous output;
//! - `Dahlquist3`: the test equation dx/dt = -k x, integrated by forward Euler with a fixed
//!   internal step of 0.1 (declared as `fixedInternalStepSize`);
//! - `Stair3`: an Int32 counter that starts at 1 and steps up by one at every whole second.
//!
//! [`models`] describes them (variables, equations, no FMI), [`description`] writes their
//! `modelDescription.xml`, [`fmi3`] is the FMI 3.0 export layer of all three (one library:
//! the instantiation token picks the model), [`pack`] writes the `.fmu` files.
//!
//! `cargo run --release -p fmi3_test_fmus --bin pack_fmi3_test_fmus` writes
//! `target/fmu/{Feedthrough3,Dahlquist3,Stair3}.fmu` (`$CARGO_TARGET_DIR/fmu/` when set).
pub mod description;
pub mod fmi3;
pub mod models;
pub mod pack;
