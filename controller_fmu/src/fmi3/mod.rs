//! The controller's FMI 3.0 co-simulation export: the same model
//! ([`crate::fmi2::model::ControllerModel`]), variable table, GUID and FMU states as the FMI
//! 2.0 one, exported by the frame's FMI 3.0 layer (`fmi_export::export_fmi3!`: its state
//! machine table, guard, logger and `modelDescription.xml`) into the same shared library as
//! the 34 `fmi2*` functions, so an importer of either version finds its own symbols.
//!
//! - [`model_description`]: the FMI 3.0 `modelDescription.xml` from the table
//!   (`instantiationToken` = the GUID; `time`, the independent variable FMI 3.0 requires,
//!   after the table's value references);
//! - [`package`]: the `.fmu` with `binaries/x86_64-linux/`.
//!
//! Variables keep their structured scalar names (`nbr[3].est_x`) rather than becoming FMI
//! 3.0 arrays: the master addresses each neighbour slot on its own (`nbr[j].valid` switches
//! one slot off), fmpy's input tables and CSV results hold scalars by name, and the same
//! names in both versions make the two FMUs interchangeable in a scenario and comparable
//! column by column.
pub mod model_description;
pub mod package;

// The FMI functions the frame generates: documented by the standard.
#[allow(missing_docs)]
mod exports {
    fmi_export::export_fmi3!(crate::fmi2::model::ControllerModel);
}

pub use exports::*;
pub use model_description::model_description_xml3;
pub use package::{library_path_in_fmu3, write_fmu3};

use crate::fmi2::variables::VariableTable;

/// The file name `pack --fmi-version 3` writes by default (the model identifier, and so the
/// library's name, stays `FormationController`).
pub const FMU_FILE_STEM: &str = "FormationController3";

/// The value reference of `time`, the independent variable: the first after the table's.
pub fn time_vr(table: &VariableTable) -> u32 {
    fmi_export::fmi3::time_vr(table.table())
}
