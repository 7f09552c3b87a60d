//! Injected faults, for tests of importers: an FMU packed with a `resources/faults.txt`
//! misbehaves on purpose. Each instance reads the file of its own FMU in `fmi2Instantiate`,
//! so broken and healthy FMUs can run side by side in one process.
//!
//! The file holds `key = value` lines (`#` starts a comment):
//! - `instantiate = fail`: `fmi2Instantiate` logs an error and returns NULL;
//! - `do_step_error_at = T`: the `fmi2DoStep` whose step `[t, t + h)` contains `T` returns
//!   `fmi2Error`;
//! - `do_step_discard_at = T`: that step returns `fmi2Discard` and the instance reports
//!   `fmi2Terminated = true` with last successful time `t`;
//! - `do_step_abort_at = T`: that step aborts the process (a crashing FMU);
//! - `do_step_segfault_at = T`: that step writes to an unmapped address (SIGSEGV).

use std::path::Path;

use crate::error::Error;

/// The name of the file inside `resources/`.
pub const FILE_NAME: &str = "faults.txt";

/// What to break. The default breaks nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Faults {
    pub fail_instantiate: bool,
    pub do_step_error_at: Option<f64>,
    pub do_step_discard_at: Option<f64>,
    pub do_step_abort_at: Option<f64>,
    pub do_step_segfault_at: Option<f64>,
}

impl Faults {
    /// Parse the text of a faults file; the error names the line and the problem.
    pub fn parse(text: &str) -> Result<Faults, Error> {
        let mut faults = Faults::default();
        for (number, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let (key, value) = line.split_once('=').ok_or_else(|| Error::FaultSyntax {
                line: number + 1,
                text: line.to_string(),
            })?;
            let (key, value) = (key.trim(), value.trim());
            let time = || {
                value
                    .parse::<f64>()
                    .ok()
                    .filter(|t| t.is_finite())
                    .ok_or_else(|| Error::FaultTime {
                        line: number + 1,
                        key: key.to_string(),
                        value: value.to_string(),
                    })
            };
            match key {
                "instantiate" if value == "fail" => faults.fail_instantiate = true,
                "instantiate" => {
                    return Err(Error::FaultInstantiate {
                        line: number + 1,
                        value: value.to_string(),
                    })
                }
                "do_step_error_at" => faults.do_step_error_at = Some(time()?),
                "do_step_discard_at" => faults.do_step_discard_at = Some(time()?),
                "do_step_abort_at" => faults.do_step_abort_at = Some(time()?),
                "do_step_segfault_at" => faults.do_step_segfault_at = Some(time()?),
                _ => {
                    return Err(Error::FaultKey {
                        line: number + 1,
                        key: key.to_string(),
                    })
                }
            }
        }
        Ok(faults)
    }

    /// Read `resources/faults.txt` under the resource directory, if there is one.
    pub fn load(resources: &Path) -> Result<Faults, Error> {
        let path = resources.join(FILE_NAME);
        match std::fs::read_to_string(&path) {
            Ok(text) => Faults::parse(&text).map_err(|e| Error::FaultsFile {
                path,
                error: Box::new(e),
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Faults::default()),
            Err(e) => Err(Error::FaultsFile {
                path,
                error: Box::new(e),
            }),
        }
    }
}

/// Does the step `[t, t + h)` contain `at`?
pub fn step_contains(at: Option<f64>, t: f64, h: f64) -> bool {
    at.is_some_and(|at| t <= at && at < t + h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_key_and_rejects_typos() {
        let f = Faults::parse(
            "# broken\ninstantiate = fail\ndo_step_error_at = 0.5\ndo_step_discard_at=1\ndo_step_abort_at = 2 # crash\ndo_step_segfault_at = 3\n",
        )
        .unwrap();
        assert!(f.fail_instantiate);
        assert_eq!(f.do_step_error_at, Some(0.5));
        assert_eq!(f.do_step_discard_at, Some(1.0));
        assert_eq!(f.do_step_abort_at, Some(2.0));
        assert_eq!(f.do_step_segfault_at, Some(3.0));
        assert_eq!(Faults::parse("").unwrap(), Faults::default());
        let e = Faults::parse("\ndo_step_eror_at = 1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("do_step_eror_at"), "{e}");
        assert!(Faults::parse("do_step_error_at = soon").is_err());
        assert!(Faults::parse("do_step_error_at = nan").is_err());
    }

    #[test]
    fn step_contains_its_left_end_only() {
        assert!(step_contains(Some(0.5), 0.5, 0.1));
        assert!(step_contains(Some(0.55), 0.5, 0.1));
        assert!(!step_contains(Some(0.6), 0.5, 0.1));
        assert!(!step_contains(None, 0.5, 0.1));
    }
}
