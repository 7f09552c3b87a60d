//! Alias variables: FMI 2.0 lets variables of one base type share a value reference; they
//! are then one value under several names (section 2.2.7).

use std::collections::HashMap;

use super::{Causality, ModelDescriptionError, ScalarVariable, VariableType};

/// Value references shared by variables of one base type make them aliases of one value
/// (FMI 2.0, section 2.2.7). Refused: an alias set with more than one variable a master sets
/// (inputs and parameters: setting one would overwrite the other), or with different start
/// values.
pub(super) fn check(variables: &[ScalarVariable]) -> Result<(), ModelDescriptionError> {
    // Integer and Enumeration share fmi2GetInteger/fmi2SetInteger: one base type.
    let base = |ty: VariableType| match ty {
        VariableType::Real => 0u8,
        VariableType::Integer | VariableType::Enumeration => 1,
        VariableType::Boolean => 2,
        VariableType::String => 3,
        // FMI 2.0 has no others (FMI 3.0 descriptions do not come here).
        _ => 4,
    };
    let settable =
        |v: &ScalarVariable| matches!(v.causality, Causality::Input | Causality::Parameter);
    let mut first_of: HashMap<(u8, u32), usize> = HashMap::new();
    let mut settable_of: HashMap<(u8, u32), usize> = HashMap::new();
    let mut start_of: HashMap<(u8, u32), usize> = HashMap::new();
    for (i, v) in variables.iter().enumerate() {
        let key = (base(v.ty), v.value_reference);
        let first = *first_of.entry(key).or_insert(i);
        let clash = |other: usize, why: &str| {
            let o = &variables[other];
            Err(ModelDescriptionError::Variable {
                line: v.line,
                element: "ScalarVariable".to_owned(),
                variable: v.name.clone(),
                message: format!(
                    "valueReference {} is also that of the {} {:?} on line {}, which makes them aliases of one value, but {why}",
                    v.value_reference, o.ty, o.name, o.line
                ),
            })
        };
        if first == i {
            if settable(v) {
                settable_of.insert(key, i);
            }
            if v.start.is_some() {
                start_of.insert(key, i);
            }
            continue;
        }
        if settable(v) {
            if let Some(&other) = settable_of.get(&key) {
                return clash(
                    other,
                    &format!(
                        "both are set by the master ({} and {}): an alias set may hold one input or parameter at most",
                        variables[other].causality, v.causality
                    ),
                );
            }
            settable_of.insert(key, i);
        }
        if let Some(start) = &v.start {
            match start_of.get(&key) {
                Some(&other) if variables[other].start.as_ref() != Some(start) => {
                    return clash(
                        other,
                        &format!(
                            "their start values differ ({} and {start})",
                            variables[other]
                                .start
                                .as_ref()
                                .map(ToString::to_string)
                                .unwrap_or_default()
                        ),
                    )
                }
                Some(_) => {}
                None => {
                    start_of.insert(key, i);
                }
            }
        }
    }
    Ok(())
}
