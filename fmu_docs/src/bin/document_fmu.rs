//! Add `documentation/` (the licences of every crate in the library, and an index page) to a
//! packed FMU:
//!
//! ```sh
//! cargo run --release -p fmu_docs --bin document_fmu -- FMU PACKAGE
//! ```
//!
//! The pack commands run this after writing the archive, so the FMU packages themselves do
//! not depend on the licence tooling (and it does not appear among their crates).
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, package] = args.as_slice() else {
        eprintln!("usage: document_fmu FMU PACKAGE");
        return ExitCode::from(2);
    };
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    match fmu_docs::document_fmu(
        Path::new(fmu),
        &workspace,
        package,
        env!("CARGO_PKG_VERSION"),
    ) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("document_fmu: {fmu}: {e}");
            ExitCode::FAILURE
        }
    }
}
