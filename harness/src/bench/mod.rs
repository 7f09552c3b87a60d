//! `harness bench`: how fast everything runs on this machine, as figures to compare.
//!
//! Sections (each figure a median over repeated runs, with min and max):
//! - [`closed_loop`]: five submarines for 200 s through `harness run`'s engine and as a
//!   `harness run` process, FMU and native controllers; the scaling with the group size N;
//!   and the particle plant's scaling from 5 to 1024 vehicles;
//! - [`plant`]: the rapier fleet's cost per vehicle-step against an RK4 floor ([`rk4`]);
//! - [`fmu_step`]: one `fmi2DoStep` of the controller FMU through the importer;
//! - [`fmpy`]: `harness simulate` against fmpy's `simulate_fmu`, outputs checked identical.
//!
//! The figures print as tables; `--markdown FILE` also writes them, with the machine, into
//! FILE (between the markers [`BEGIN_MARKER`] and [`END_MARKER`] when FILE already has them,
//! so that the text around the figures stays). Timings live here, never in asserting tests.

use anyhow::{anyhow, Context as _};
pub mod closed_loop;
pub mod fmpy;
pub mod fmu_step;
pub mod machine;
pub mod plant;
pub mod rk4;
pub mod stats;
pub mod table;

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::ValueEnum;

pub use machine::Machine;
pub use table::Table;

/// The line before the generated figures in a Markdown file.
pub const BEGIN_MARKER: &str = "<!-- harness bench: figures begin -->";
/// The line after them.
pub const END_MARKER: &str = "<!-- harness bench: figures end -->";

/// The sections, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Section {
    /// Five submarines, 200 s, FMU and native controllers, in-process and as a process.
    ClosedLoop,
    /// Wall time per simulated second for N = 2 to 64 vehicles.
    Scaling,
    /// The same for N = 5 to 1024 particles (observer off).
    Particles,
    /// Cost per vehicle-step of the rapier fleet against the RK4 floor.
    Plant,
    /// Cost of one fmi2DoStep of the controller FMU.
    Fmu,
    /// harness simulate against fmpy's simulate_fmu.
    Fmpy,
}

impl Section {
    /// Every section.
    pub const ALL: [Section; 6] = [
        Section::ClosedLoop,
        Section::Scaling,
        Section::Particles,
        Section::Plant,
        Section::Fmu,
        Section::Fmpy,
    ];
}

/// Arguments of `harness bench`.
// The field docs are clap's help text, shown as written: `<target dir>`, `<name>` and
// `[default: ..]` are words of the help, not HTML or links.
#[allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]
#[derive(Debug, Default, clap::Args)]
pub struct BenchArgs {
    /// Samples per figure (median, min and max over them) [default: 5; 1 with --quick].
    #[arg(long, value_name = "N")]
    pub repeat: Option<usize>,
    /// A smoke run: tiny sizes, one sample. Its figures mean little.
    #[arg(long)]
    pub quick: bool,
    /// Also write the figures and the machine as Markdown into FILE.
    #[arg(long, value_name = "FILE")]
    pub markdown: Option<PathBuf>,
    /// Run only this section (repeatable) [default: all].
    #[arg(long = "section", value_enum, value_name = "NAME")]
    pub sections: Vec<Section>,
    /// The controller FMU (15 neighbour slots or more)
    /// [default: <target dir>/fmu/FormationController.fmu].
    #[arg(long, value_name = "FMU")]
    pub fmu: Option<PathBuf>,
    /// The controller FMU for the scaling's largest group and the FMU section's 63
    /// neighbours, 63 neighbour slots or more
    /// [default: <target dir>/fmu/FormationController64.fmu, packed with
    /// `pack --max-vehicles 64` when missing or older than --fmu].
    #[arg(long = "fmu-64", value_name = "FMU")]
    pub fmu_64: Option<PathBuf>,
    /// The closed-loop scenario [default: models/scenarios/fig4_2_parallel_sub.toml].
    #[arg(long, value_name = "TOML")]
    pub scenario: Option<PathBuf>,
    /// The Feedthrough test FMU [default: <target dir>/fmu/Feedthrough.fmu].
    #[arg(long, value_name = "FMU")]
    pub feedthrough: Option<PathBuf>,
    /// The Python that has fmpy [default: $FMPY_PYTHON, else .venv/bin/python of the
    /// current directory or a parent].
    #[arg(long, value_name = "PYTHON")]
    pub python: Option<PathBuf>,
}

/// How much each section does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sizes {
    /// Samples per figure.
    pub repeat: usize,
    /// Physics steps per plant sample.
    pub plant_steps: usize,
    /// Control periods per FMU sample.
    pub fmu_steps: usize,
    /// Communication steps of the simulate-against-fmpy runs.
    pub simulate_steps: usize,
    /// Simulated seconds of the five-submarine runs.
    pub closed_loop_duration: f64,
    /// Simulated seconds per run of the scaling series.
    pub scaling_duration: f64,
    /// The group sizes of the scaling series.
    pub group_sizes: &'static [usize],
    /// Simulated seconds per particle run up to N = 64 (less beyond:
    /// [`closed_loop::particle_duration`]).
    pub particle_duration: f64,
    /// The group sizes of the particle series.
    pub particle_sizes: &'static [usize],
}

impl Sizes {
    /// The full run.
    pub const FULL: Sizes = Sizes {
        repeat: 5,
        plant_steps: 20_000,
        fmu_steps: 20_000,
        simulate_steps: 100_000,
        closed_loop_duration: 200.0,
        scaling_duration: 20.0,
        group_sizes: &closed_loop::GROUP_SIZES,
        particle_duration: 20.0,
        particle_sizes: &closed_loop::PARTICLE_GROUP_SIZES,
    };
    /// The smoke run.
    pub const QUICK: Sizes = Sizes {
        repeat: 1,
        plant_steps: 200,
        fmu_steps: 100,
        simulate_steps: 1_000,
        closed_loop_duration: 2.0,
        scaling_duration: 0.5,
        group_sizes: &[2, 4],
        particle_duration: 0.5,
        particle_sizes: &[5, 16],
    };

    fn from_args(args: &BenchArgs) -> anyhow::Result<Sizes> {
        let mut sizes = if args.quick {
            Sizes::QUICK
        } else {
            Sizes::FULL
        };
        if let Some(n) = args.repeat {
            if n == 0 {
                return Err(anyhow!("--repeat must be at least 1"));
            }
            sizes.repeat = n;
        }
        Ok(sizes)
    }
}

/// Where the pack binaries put `fmu/`: `$CARGO_TARGET_DIR` when set (relative to the project
/// root when relative), else `<project root>/target`.
pub fn target_dir() -> PathBuf {
    let fmu = crate::scenario::default_fmu_path();
    fmu.parent()
        .and_then(Path::parent)
        .map_or_else(|| PathBuf::from("target"), Path::to_path_buf)
}

/// An FMU the sections need: the one given (it must exist), else the default one under the
/// target directory, packed with `package`'s `bin` when missing.
fn require_fmu(
    given: Option<&Path>,
    default_name: &str,
    package: &str,
    bin: &str,
) -> anyhow::Result<PathBuf> {
    let path = given.map_or_else(
        || target_dir().join("fmu").join(default_name),
        Path::to_path_buf,
    );
    if path.is_file() {
        Ok(path)
    } else if given.is_some() {
        Err(anyhow!("{}: no such FMU", path.display()))
    } else {
        crate::run::setup::pack_missing(&path, package, bin)?;
        Ok(path)
    }
}

/// Everything a bench run found: the machine and one table per section.
#[derive(Clone, Debug)]
pub struct BenchReport {
    /// The machine the figures were measured on.
    pub machine: Machine,
    /// The command line that produced them.
    pub command: String,
    /// One table per section.
    pub tables: Vec<Table>,
}

impl BenchReport {
    /// The Markdown of the figures: the machine, the command, one subsection per table.
    pub fn to_markdown(&self) -> String {
        let m = &self.machine;
        let mut out = format!(
            "Measured {} on {} ({} logical CPUs), {}, {}, load average {} at the start (at the end: {}), with `{}`.\n\n",
            m.date, m.cpu, m.cores, m.os, m.rustc, m.load, machine::load_average(), self.command
        );
        for t in &self.tables {
            out.push_str(&t.to_markdown());
        }
        out
    }
}

/// Put `figures` into the Markdown file `path`: between the markers when it has them,
/// otherwise as the whole file (with the markers, for the next time).
pub fn write_markdown(path: &Path, figures: &str) -> anyhow::Result<()> {
    let block = format!("{BEGIN_MARKER}\n{figures}{END_MARKER}\n");
    let text = match std::fs::read_to_string(path) {
        Ok(old) => match (old.find(BEGIN_MARKER), old.find(END_MARKER)) {
            (Some(b), Some(e)) if b < e => {
                let after = &old[e + END_MARKER.len()..];
                format!(
                    "{}{block}{}",
                    &old[..b],
                    after.strip_prefix('\n').unwrap_or(after)
                )
            }
            _ => format!("# Benchmarks\n\n{block}"),
        },
        Err(_) => format!("# Benchmarks\n\n{block}"),
    };
    std::fs::write(path, text).with_context(|| path.display().to_string())
}

/// Run `harness bench`: print each section's table as it finishes; fail when a section
/// failed (then no Markdown is written).
#[expect(
    clippy::expect_used,
    reason = "each section's inputs are loaded and checked before the loop"
)]
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let sizes = Sizes::from_args(args)?;
    let sections: Vec<Section> = if args.sections.is_empty() {
        Section::ALL.to_vec()
    } else {
        Section::ALL
            .into_iter()
            .filter(|s| args.sections.contains(s))
            .collect()
    };
    let needs = |s: Section| sections.contains(&s);
    let controller = if sections.iter().any(|s| *s != Section::Plant) {
        Some(require_fmu(
            args.fmu.as_deref(),
            "FormationController.fmu",
            "controller_fmu",
            "pack",
        )?)
    } else {
        None
    };
    let feedthrough = if needs(Section::Fmpy) {
        Some(require_fmu(
            args.feedthrough.as_deref(),
            "Feedthrough.fmu",
            "feedthrough_fmu",
            "pack_feedthrough",
        )?)
    } else {
        None
    };
    let scenario_path = args
        .scenario
        .clone()
        .unwrap_or_else(|| crate::scenario::project_root().join(closed_loop::SCENARIO));
    let scenario = if needs(Section::ClosedLoop) || needs(Section::Scaling) {
        Some(closed_loop::load_scenario(&scenario_path)?)
    } else {
        None
    };
    let particles = if needs(Section::Particles) {
        Some(closed_loop::load_scenario(
            &crate::scenario::project_root().join(closed_loop::PARTICLE_SCENARIO),
        )?)
    } else {
        None
    };
    let machine = Machine::detect();
    println!(
        "harness bench{}: {} ({} logical CPUs), {}, {}, {}, load average {}",
        if args.quick { " --quick" } else { "" },
        machine.cpu,
        machine.cores,
        machine.os,
        machine.rustc,
        machine.date,
        machine.load
    );
    println!(
        "figures: median [min, max] over {} sample(s)\n",
        sizes.repeat
    );
    let mut tables = Vec::new();
    let mut failures = Vec::new();
    for section in sections {
        let result = match section {
            Section::ClosedLoop => closed_loop::section(
                scenario.as_ref().expect("loaded"),
                &scenario_path,
                controller.as_deref().expect("checked"),
                &sizes,
            ),
            Section::Particles => {
                let largest = sizes.particle_sizes.iter().copied().max().unwrap_or(1);
                let largest = largest.min(closed_loop::MAX_FMU_GROUP);
                let default_fmu = controller.as_deref().expect("checked");
                large_controller(default_fmu, None, largest).and_then(|fmu| {
                    closed_loop::particle_section(particles.as_ref().expect("loaded"), &fmu, &sizes)
                })
            }
            Section::Scaling => {
                let largest = sizes.group_sizes.iter().copied().max().unwrap_or(1);
                let default_fmu = controller.as_deref().expect("checked");
                let large = large_controller(default_fmu, args.fmu_64.as_deref(), largest);
                large.and_then(|fmu| {
                    closed_loop::scaling_section(
                        scenario.as_ref().expect("loaded"),
                        &scenario_path,
                        &fmu,
                        &sizes,
                    )
                })
            }
            Section::Plant => plant::section(&sizes),
            Section::Fmu => {
                let default_fmu = controller.as_deref().expect("checked");
                large_controller(
                    default_fmu,
                    args.fmu_64.as_deref(),
                    fmu_step::LARGE_NEIGHBOURS + 1,
                )
                .and_then(|large| fmu_step::section(default_fmu, &large, &sizes))
            }
            Section::Fmpy => {
                let python = fmpy::find_python(args.python.as_deref());
                fmpy::section(
                    controller.as_deref().expect("checked"),
                    feedthrough.as_deref().expect("checked"),
                    python.as_deref(),
                    &sizes,
                )
            }
        };
        match result {
            Ok(table) => {
                if let Some(why) = table.skipped() {
                    eprintln!("harness bench: the {section:?} section is skipped: {why}");
                }
                println!("{}", table.to_text());
                tables.push(table);
            }
            Err(e) => {
                println!("== {section:?}: FAILED\n  {e:#}\n");
                failures.push(format!("{section:?}: {e:#}"));
            }
        }
        let _ = std::io::stdout().flush();
    }
    if !failures.is_empty() {
        anyhow::bail!(
            "{} section(s) failed{}:\n{}",
            failures.len(),
            if args.markdown.is_some() {
                ", no Markdown written"
            } else {
                ""
            },
            failures.join("\n")
        );
    }
    if let Some(path) = &args.markdown {
        let report = BenchReport {
            machine,
            command: command_line(args),
            tables,
        };
        write_markdown(path, &report.to_markdown())?;
        println!("figures written to {}", path.display());
    }
    Ok(())
}

/// The controller FMU for groups of `largest`: `given`, else the default one when it has the
/// slots, else `<target dir>/fmu/FormationController<largest>.fmu`, packed when missing.
fn large_controller(
    default_fmu: &Path,
    given: Option<&Path>,
    largest: usize,
) -> anyhow::Result<PathBuf> {
    match given {
        Some(p) if p.is_file() => Ok(p.to_path_buf()),
        Some(p) => Err(anyhow!("{}: no such FMU", p.display())),
        None if closed_loop::slots_of(default_fmu).unwrap_or(0) + 1 >= largest => {
            Ok(default_fmu.to_path_buf())
        }
        None => closed_loop::large_fmu(
            default_fmu,
            &target_dir()
                .join("fmu")
                .join(format!("FormationController{largest}.fmu")),
            largest,
        ),
    }
}

/// The command that reproduces these figures (paths as given).
fn command_line(args: &BenchArgs) -> String {
    let mut parts = vec!["cargo run --release -p harness -- bench".to_owned()];
    if args.quick {
        parts.push("--quick".into());
    }
    if let Some(n) = args.repeat {
        parts.push(format!("--repeat {n}"));
    }
    for s in &args.sections {
        parts.push(format!(
            "--section {}",
            s.to_possible_value()
                .map_or(String::new(), |v| v.get_name().to_owned())
        ));
    }
    if let Some(p) = &args.markdown {
        parts.push(format!("--markdown {}", p.display()));
    }
    parts.join(" ")
}

/// `path` as the figures name it: relative to the project root when it lies inside it, so
/// BENCHMARKS.md names no machine's directories.
fn shown(path: &Path) -> String {
    let root = crate::scenario::project_root();
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    absolute
        .strip_prefix(&root)
        .unwrap_or(path)
        .display()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_replaces_only_between_markers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("B.md");
        write_markdown(&path, "first\n").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            format!("# Benchmarks\n\n{BEGIN_MARKER}\nfirst\n{END_MARKER}\n")
        );
        let edited =
            format!("# Mine\nintro\n{BEGIN_MARKER}\nold\n{END_MARKER}\n## Analysis\nkept\n");
        std::fs::write(&path, edited).unwrap();
        write_markdown(&path, "new\n").unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("# Mine\nintro\n{BEGIN_MARKER}\nnew\n{END_MARKER}\n## Analysis\nkept\n")
        );
    }
}
