//! The FMI 3.0 co-simulation export layer, beside the FMI 2.0 one (`crate::fmi2`) and built
//! on it: the same variable table (value references, names, start values, units, GUID), the
//! same instance, controller and FMU states. What is FMI 3.0's own:
//!
//! - [`machine`]: the FMI 3.0 co-simulation state machine as one table;
//! - `exports`: the 62 `fmi3*` functions of the common and co-simulation interfaces, in the
//!   same shared library as the 34 `fmi2*` ones (an importer of either version finds its
//!   own symbols);
//! - [`model_description`]: `modelDescription.xml` for FMI 3.0 (`instantiationToken` = the
//!   GUID of the table, `Float64`/`Int32`/`Boolean` elements, a `time` variable, which FMI
//!   3.0 requires and the table has not, after the table's value references);
//! - [`package`]: the `.fmu` with `binaries/x86_64-linux/`.
//!
//! Variables keep their structured scalar names (`nbr[3].est_x`) rather than becoming FMI
//! 3.0 arrays: the master addresses each neighbour slot on its own (`nbr[j].valid` switches
//! one slot off), fmpy's input tables and CSV results hold scalars by name, and the same
//! names in both versions make the two FMUs interchangeable in a scenario and comparable
//! column by column.
//!
//! Event mode, early return, intermediate update, clocks and structural parameters are
//! declared as not supported (`hasEventMode`, `mightReturnEarlyFromDoStep`,
//! `providesIntermediateUpdate`, `canReturnEarlyAfterIntermediateUpdate` all false);
//! `fmi3InstantiateCoSimulation` refuses `eventModeUsed` or `earlyReturnAllowed` true, and
//! the calls of those modes are illegal in every state.
mod exports;
pub mod machine;
pub mod model_description;
pub mod package;

pub use exports::*;
pub use model_description::model_description_xml3;
pub use package::{library_path_in_fmu3, write_fmu3};

use crate::fmi2::variables::{VarType, VariableTable};

/// The file name `pack --fmi-version 3` writes by default (the model identifier, and so the
/// library's name, stays `FormationController`).
pub const FMU_FILE_STEM: &str = "FormationController3";

/// The value reference of `time`, the independent variable: the first after the table's.
pub fn time_vr(table: &VariableTable) -> u32 {
    table.variables().len() as u32
}

/// The FMI 3.0 element name of a variable type.
pub fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
    }
}
