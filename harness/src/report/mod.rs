//! `harness report`: fly every scenario of `models/scenarios/` in parallel, each into
//! `DIR/<scenario>/` as `harness run` writes it, run the sweep definitions of
//! `models/sweeps/` (the estimator comparison), and write `DIR/index.html`.
//!
//! ```text
//! harness report [--out DIR] [--jobs N] [--scenarios GLOB] [--sweeps GLOB] [--no-sweeps] [--full]
//! ```
//!
//! - [`checks`]: what each figure must show, judged on its metrics;
//! - [`comparison`]: a sweep definition's section (who wins where, the oscillating runs);
//! - [`html`]: the page.
//!
//! A scenario that cannot be read or fails mid-run shows its error in the page; the others
//! still render, and the command exits non-zero at the end.

pub mod checks;
pub mod comparison;
pub mod html;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::output::Summary;
use crate::run::setup::{ensure_default_fmu, run_scenario, RunOptions};
use crate::run::vehicle_params;
use crate::scenario::{Backend, PlantConfig, Scenario, ThesisFigure};
use crate::sweep::definition::Definition;
use crate::sweep::plan::Shard;
use crate::sweep::{pool, run_plan, SweepOptions};

/// `harness report`.
#[derive(Args, Debug, Clone)]
pub struct ReportArgs {
    /// Output directory (default out/report).
    #[arg(long, value_name = "DIR", default_value = "out/report")]
    pub out: PathBuf,
    /// Worker threads (default: the number of cores).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Only the scenario files whose name (with or without `.toml`) matches GLOB (`*` any
    /// characters, `?` one), e.g. 'fig4_*'.
    #[arg(long, value_name = "GLOB", default_value = "*")]
    pub scenarios: String,
    /// Where the scenarios are.
    #[arg(long, value_name = "DIR", default_value = "models/scenarios")]
    pub scenario_dir: PathBuf,
    /// Only the sweep definitions of --sweep-dir whose name matches GLOB.
    #[arg(long, value_name = "GLOB", default_value = "*")]
    pub sweeps: String,
    /// Where the sweep definitions are.
    #[arg(long, value_name = "DIR", default_value = "models/sweeps")]
    pub sweep_dir: PathBuf,
    /// Leave out the sweeps.
    #[arg(long)]
    pub no_sweeps: bool,
    /// The sweeps' full seed sets (`full_seeds`) instead of the default, smaller ones.
    #[arg(long)]
    pub full: bool,
    /// No progress bar and no summary on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// One scenario in the report.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The scenario file.
    pub file: PathBuf,
    /// The scenario's name (the file stem when it cannot be read).
    pub name: String,
    /// The scenario's description.
    pub description: String,
    /// The figure of the thesis the scenario reproduces, if any.
    pub thesis: Option<ThesisFigure>,
    /// The run's `summary.json`, when it finished.
    pub summary: Option<Summary>,
    /// The thesis's claims checked against the run.
    pub checks: Vec<checks::Check>,
    /// SVG files relative to the report directory.
    pub plots: Vec<String>,
    /// The run's `replay.html` relative to the report directory, when it wrote one.
    pub replay: Option<String>,
    /// Why the scenario could not be flown or stopped early.
    pub error: Option<String>,
    /// How long the run took, s.
    pub wall_time_s: Option<f64>,
}

/// `*` and `?` glob match of the whole `text`.
pub fn glob_match(pattern: &str, text: &str) -> bool {
    fn go(p: &[char], t: &[char]) -> bool {
        match p.split_first() {
            None => t.is_empty(),
            Some(('*', rest)) => (0..=t.len()).any(|i| go(rest, &t[i..])),
            Some(('?', rest)) => !t.is_empty() && go(rest, &t[1..]),
            Some((c, rest)) => t.first() == Some(c) && go(rest, &t[1..]),
        }
    }
    let p: Vec<char> = pattern.chars().collect();
    let t: Vec<char> = text.chars().collect();
    go(&p, &t)
}

/// Why a scenario or a sweep of the report could not be flown, or its files not found. The
/// report shows the message in the page (the error of one scenario does not stop the others).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A directory of scenarios or sweeps that cannot be listed.
    #[error("cannot read {}: {error}", dir.display())]
    ReadDir {
        /// The directory.
        dir: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A scenario file that is refused.
    #[error("{0}")]
    Scenario(crate::scenario::ScenarioError),
    /// Two scenarios with one name, which would share an output directory.
    #[error("{}: the name `{name}` is already taken by {}: every scenario needs its own output directory", file.display(), other.display())]
    NameTaken {
        /// The later file.
        file: PathBuf,
        /// The name.
        name: String,
        /// The file that has it first.
        other: PathBuf,
    },
    /// A sweep definition that is refused.
    #[error(transparent)]
    Sweep(Box<crate::sweep::SweepError>),
    /// A sweep's table that cannot be created.
    #[error("cannot create {}: {error}", path.display())]
    CreateCsv {
        /// The table.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A sweep that failed as a whole while writing its table.
    #[error("{}: {error}", csv.display())]
    SweepRun {
        /// The table.
        csv: PathBuf,
        /// Why.
        error: Box<crate::sweep::SweepError>,
    },
}

/// The `.toml` files of `dir` whose name or stem matches `pattern`, in natural order of their
/// names (numbers compared as numbers, so `fig5_7` comes before `fig5_10`).
pub fn list(dir: &Path, pattern: &str) -> Result<Vec<PathBuf>, ReportError> {
    let read = std::fs::read_dir(dir).map_err(|error| ReportError::ReadDir {
        dir: dir.to_path_buf(),
        error,
    })?;
    let mut files: Vec<PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            let stem = p.file_stem().map(|n| n.to_string_lossy().into_owned());
            [name, stem]
                .into_iter()
                .flatten()
                .any(|n| glob_match(pattern, &n))
        })
        .collect();
    files.sort_by_cached_key(|p| natural_key(&p.to_string_lossy()));
    Ok(files)
}

/// A sort key that orders runs of digits by their value and everything else as text.
fn natural_key(name: &str) -> Vec<(String, u64)> {
    let mut key = Vec::new();
    let mut text = String::new();
    let mut chars = name.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_ascii_digit() {
            let mut number = 0u64;
            while let Some(d) = chars.peek().and_then(|c| c.to_digit(10)) {
                number = number.saturating_mul(10).saturating_add(u64::from(d));
                chars.next();
            }
            key.push((std::mem::take(&mut text), number));
        } else {
            text.push(c);
            chars.next();
        }
    }
    key.push((text, 0));
    key
}

/// The plots a run wrote in `dir`, in reading order, relative to the report directory.
fn plots(report: &Path, dir: &Path) -> Vec<String> {
    const ORDER: [&str; 5] = [
        "trajectories.svg",
        "order_parameter.svg",
        "center_spread.svg",
        "estimate_errors.svg",
        "depth.svg",
    ];
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".svg"))
                .collect()
        })
        .unwrap_or_default();
    found.sort_by_key(|n| {
        (
            ORDER.iter().position(|o| o == n).unwrap_or(ORDER.len()),
            n.clone(),
        )
    });
    let prefix = dir.strip_prefix(report).unwrap_or(dir);
    found
        .into_iter()
        .map(|n| prefix.join(n).to_string_lossy().into_owned())
        .collect()
}

fn context(scenario: &Scenario) -> checks::Context {
    checks::Context {
        omega0: vehicle_params(scenario)
            .ok()
            .and_then(|p| p.first().map(|p| p.omega0))
            .unwrap_or(f64::NAN),
        submarine: matches!(scenario.plant, PlantConfig::Submarine { .. }),
        virtual_vehicles: !scenario.virtual_vehicles.is_empty(),
    }
}

/// A scenario file read, or why not.
struct Loaded {
    file: PathBuf,
    scenario: Result<Scenario, ReportError>,
}

fn load(files: Vec<PathBuf>) -> Vec<Loaded> {
    let mut loaded: Vec<Loaded> = Vec::new();
    for file in files {
        let mut scenario = Scenario::from_file(&file).map_err(ReportError::Scenario);
        if let Ok(s) = &scenario {
            let clash = loaded
                .iter()
                .find(|l| l.scenario.as_ref().is_ok_and(|o| o.name == s.name));
            if let Some(other) = clash {
                scenario = Err(ReportError::NameTaken {
                    file: file.clone(),
                    name: s.name.clone(),
                    other: other.file.clone(),
                });
            }
        }
        loaded.push(Loaded { file, scenario });
    }
    loaded
}

fn fly(loaded: &Loaded, out: &Path, fmu_problem: Option<&str>) -> Entry {
    let stem = loaded
        .file
        .file_stem()
        .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
    let mut entry = Entry {
        file: loaded.file.clone(),
        name: stem,
        description: String::new(),
        thesis: None,
        summary: None,
        checks: Vec::new(),
        plots: Vec::new(),
        replay: None,
        error: None,
        wall_time_s: None,
    };
    let scenario = match &loaded.scenario {
        Ok(s) => s,
        Err(e) => {
            entry.error = Some(e.to_string());
            return entry;
        }
    };
    entry.name = scenario.name.clone();
    entry.description = scenario.description.clone();
    entry.thesis = scenario.thesis.clone();
    if let (Backend::Fmu, Some(problem)) = (scenario.controller.backend, fmu_problem) {
        entry.error = Some(problem.to_owned());
        return entry;
    }
    let dir = out.join(&scenario.name);
    let options = RunOptions {
        out_dir: Some(dir.clone()),
        progress: false,
        ..RunOptions::default()
    };
    let started = Instant::now();
    match run_scenario(scenario, &options) {
        Ok(report) => {
            if let Some(t) = &scenario.thesis {
                entry.checks =
                    checks::for_figure(&t.figure, &report.summary.metrics, &context(scenario));
            }
            entry.summary = Some(report.summary);
        }
        Err(e) => entry.error = Some(e.to_string()),
    }
    entry.wall_time_s = Some(started.elapsed().as_secs_f64());
    entry.plots = plots(out, &dir);
    entry.replay = dir.join("replay.html").is_file().then(|| {
        let relative = dir.strip_prefix(out).unwrap_or(&dir).join("replay.html");
        relative.to_string_lossy().into_owned()
    });
    entry
}

fn bar(len: usize, what: &str, enabled: bool) -> ProgressBar {
    if !(enabled && std::io::stderr().is_terminal()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {what} ({{elapsed}})"))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Run the subcommand; the error is the message for the user.
pub fn execute(args: &ReportArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let jobs = match args.jobs {
        Some(0) => anyhow::bail!("--jobs 0: give at least one worker"),
        Some(n) => n,
        None => pool::default_jobs(),
    };
    let files = list(&args.scenario_dir, &args.scenarios)?;
    if files.is_empty() {
        anyhow::bail!(
            "no scenario in {} matches `{}`",
            args.scenario_dir.display(),
            args.scenarios
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let loaded = load(files);
    // Build the default FMU once, before the workers need it.
    let fmu_problem = loaded
        .iter()
        .filter_map(|l| l.scenario.as_ref().ok())
        .filter(|s| s.controller.backend == Backend::Fmu)
        .find_map(|s| ensure_default_fmu(&s.controller.fmu).err())
        .map(|e| e.to_string());

    let progress = bar(loaded.len(), "scenarios", !args.quiet);
    let mut entries = Vec::with_capacity(loaded.len());
    pool::run_ordered(
        loaded.len(),
        jobs,
        |i| fly(&loaded[i], &args.out, fmu_problem.as_deref()),
        |i, result| {
            entries.push(result.unwrap_or_else(|e| Entry {
                file: loaded[i].file.clone(),
                name: loaded[i].file.display().to_string(),
                description: String::new(),
                thesis: None,
                summary: None,
                checks: Vec::new(),
                plots: Vec::new(),
                replay: None,
                error: Some(e.to_string()),
                wall_time_s: None,
            }))
        },
        |n| progress.set_position(n as u64),
    );
    progress.finish_and_clear();
    let scenarios_s = started.elapsed().as_secs_f64();

    let mut sections = Vec::new();
    let mut sweep_failures = Vec::new();
    if !args.no_sweeps && args.sweep_dir.is_dir() {
        let sweep_dir = args.out.join("sweeps");
        std::fs::create_dir_all(&sweep_dir)
            .with_context(|| format!("cannot create {}", sweep_dir.display()))?;
        for file in list(&args.sweep_dir, &args.sweeps)? {
            match sweep_section(&file, &args.out, &sweep_dir, jobs, args) {
                Ok((html, failed)) => {
                    if failed > 0 {
                        sweep_failures.push(format!("{}: {failed} run(s) failed", file.display()));
                    }
                    sections.push(html);
                }
                Err(e) => {
                    sections.push(format!(
                        "<section><h2>{}</h2><pre class=\"error\">{}</pre></section>\n",
                        html::escape(&file.display().to_string()),
                        html::escape(&e.to_string())
                    ));
                    sweep_failures.push(e.to_string());
                }
            }
        }
    }
    let failed: Vec<&Entry> = entries.iter().filter(|e| e.error.is_some()).collect();
    let footer = format!(
        "{} scenario(s) in {:.1} s, {} failed; {} sweep section(s); {} worker(s); total {:.1} s.",
        entries.len(),
        scenarios_s,
        failed.len(),
        sections.len(),
        jobs,
        started.elapsed().as_secs_f64()
    );
    let index = args.out.join("index.html");
    std::fs::write(&index, html::page(&entries, &sections, &footer))
        .with_context(|| format!("cannot write {}", index.display()))?;
    if !args.quiet {
        eprintln!("harness report: {footer}\n  {}", index.display());
    }
    if !failed.is_empty() || !sweep_failures.is_empty() {
        let mut names: Vec<String> = failed.iter().map(|e| e.name.clone()).collect();
        names.extend(sweep_failures);
        anyhow::bail!(
            "the report is written ({}), but these failed: {}",
            index.display(),
            names.join("; ")
        );
    }
    Ok(())
}

/// Run the sweep definition `file` into `DIR/sweeps/<name>.csv` and render its section.
fn sweep_section(
    file: &Path,
    out: &Path,
    sweep_dir: &Path,
    jobs: usize,
    args: &ReportArgs,
) -> Result<(String, usize), ReportError> {
    let sweep = |e| ReportError::Sweep(Box::new(e));
    let def = Definition::from_file(file).map_err(sweep)?;
    let plan = def.plan(args.full).map_err(sweep)?;
    let csv = sweep_dir.join(format!("{}.csv", def.name));
    let handle = std::fs::File::create(&csv).map_err(|error| ReportError::CreateCsv {
        path: csv.clone(),
        error,
    })?;
    let options = SweepOptions {
        fly: Default::default(),
        jobs,
        shard: Shard::ALL,
        header: true,
        keep_runs: None,
        progress: !args.quiet,
    };
    let result = run_plan(&plan, &options, std::io::BufWriter::new(handle)).map_err(|error| {
        ReportError::SweepRun {
            csv: csv.clone(),
            error: Box::new(error),
        }
    })?;
    let link = csv
        .strip_prefix(out)
        .unwrap_or(&csv)
        .to_string_lossy()
        .into_owned();
    Ok((
        comparison::render(&def, &result.rows, &link, result.wall_time_s, args.full),
        result.failed,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs_match_whole_names() {
        assert!(glob_match("*", "fig4_2_parallel_sub"));
        assert!(glob_match("fig4_*", "fig4_2_parallel_sub"));
        assert!(!glob_match("fig4_*", "fig5_7_virtual_parallel"));
        assert!(glob_match("fig?_2*", "fig2_2_parallel_particle"));
        assert!(!glob_match("fig", "fig2"));
        assert!(glob_match("*.toml", "a.toml"));
    }

    #[test]
    fn figures_sort_in_natural_order() {
        let mut names = vec![
            "fig5_10_two_sub_circular",
            "fig5_7_virtual_parallel",
            "fig4_2_parallel_sub",
            "default",
            "fig5_9_two_sub_parallel",
        ];
        names.sort_by_cached_key(|n| natural_key(n));
        assert_eq!(
            names,
            [
                "default",
                "fig4_2_parallel_sub",
                "fig5_7_virtual_parallel",
                "fig5_9_two_sub_parallel",
                "fig5_10_two_sub_circular",
            ]
        );
    }
}
