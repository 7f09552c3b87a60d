//! `harness sweep ... --slurm --out FILE`: the sweep as one Slurm job array, one shard per
//! array task, merged into FILE when every task is done.
//!
//! - The work directory (`--work-dir`, default `FILE.slurm/`) holds the job script
//!   `job.sh`, the job id `job-id`, one part per shard (`part-0003-of-0004.csv` with its
//!   manifest, see [`super::part`]) and the tasks' logs `logs/task-<array index>.log`.
//!   Array task a runs shard a + 1 of M. It must be on a file system the nodes share.
//! - Each task runs this same harness binary with the same sweep arguments (paths made
//!   absolute) and `--shard $((SLURM_ARRAY_TASK_ID + 1))/M --out PART`, in the directory the
//!   command was started from, with `--jobs ${SLURM_CPUS_PER_TASK:-1}` unless `--jobs` is
//!   given.
//! - Waiting: `squeue` every poll tells the pending and running tasks; a task gone from it is
//!   done when its part is complete, failed otherwise. A failed task is reported with its
//!   state (from `scontrol show job`, else `sacct`), its exit code and its log's last lines.
//! - `--resume` keeps the complete parts of the same sweep and submits only the others.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::part::{self, part_path};
use super::plan::Shard;

/// At most this many array tasks by default (Slurm's default `MaxArraySize` is 1001).
pub const MAX_DEFAULT_SHARDS: usize = 1000;
/// Runs per task when `--shards` is not given.
pub const RUNS_PER_SHARD: usize = 4;

/// The number of shards when `--shards` is not given: one per [`RUNS_PER_SHARD`] runs,
/// at most [`MAX_DEFAULT_SHARDS`].
pub fn default_shards(runs: usize) -> usize {
    runs.div_ceil(RUNS_PER_SHARD).clamp(1, MAX_DEFAULT_SHARDS)
}

/// What `--slurm` needs beyond the sweep itself.
#[derive(Clone, Debug)]
pub struct SlurmJob {
    /// The merged table.
    pub out: PathBuf,
    /// Where the parts, logs and job script go.
    pub work_dir: PathBuf,
    /// Array tasks (shards).
    pub shards: usize,
    /// Runs of the whole sweep.
    pub runs: usize,
    /// The sweep's [`part::fingerprint`].
    pub sweep: String,
    /// The command a task runs, before `--shard` and `--out`.
    pub task_command: Vec<String>,
    /// `--jobs` was given (else each task uses its allocated CPUs).
    pub jobs_given: bool,
    /// Extra `sbatch` options (`--slurm-arg`).
    pub sbatch_args: Vec<String>,
    /// How often `squeue` is asked.
    pub poll: Duration,
    /// Say nothing on stderr but errors.
    pub quiet: bool,
}

/// Quote `word` for a POSIX shell.
pub fn shell_quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// `0-3`, `1,3`, `0-2,5`: Slurm's array index list for `indices` (sorted).
pub fn index_list(indices: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        out.push(if end > start {
            format!("{start}-{end}")
        } else {
            start.to_string()
        });
        i += 1;
    }
    out.join(",")
}

/// A `#SBATCH` option value: double-quoted when it holds anything but plain characters.
fn directive_value(value: &str) -> String {
    if value.chars().all(|c| !c.is_whitespace() && c != '"') {
        value.to_owned()
    } else {
        format!("\"{}\"", value.replace('"', "\\\""))
    }
}

/// A `#SBATCH` line for one sbatch option: `--name=value` with the value quoted if needed.
fn directive(option: &str) -> String {
    match option.split_once('=') {
        Some((name, value)) if name.starts_with('-') => {
            format!("#SBATCH {name}={}\n", directive_value(value))
        }
        _ => format!("#SBATCH {}\n", directive_value(option)),
    }
}

impl SlurmJob {
    fn logs(&self) -> PathBuf {
        self.work_dir.join("logs")
    }

    fn shard(&self, index: usize) -> Shard {
        Shard {
            index,
            count: self.shards,
        }
    }

    /// Array task `a` (0-based) runs shard `a + 1`.
    pub fn log_path(&self, task: usize) -> PathBuf {
        self.logs().join(format!("task-{task}.log"))
    }

    /// The job script that runs array tasks `tasks`.
    pub fn script(&self, tasks: &[usize], cwd: &Path) -> String {
        let mut s = String::from("#!/bin/bash\n");
        s += &format!(
            "# harness sweep on Slurm: {} runs in {} shards, array task a runs shard a + 1.\n",
            self.runs, self.shards
        );
        s += &format!(
            "# Parts, logs and this script: {}\n",
            self.work_dir.display()
        );
        s += "#SBATCH --job-name=harness-sweep\n";
        s += &format!("#SBATCH --array={}\n", index_list(tasks));
        s += &format!(
            "#SBATCH --output={}\n",
            directive_value(&self.logs().join("task-%a.log").to_string_lossy())
        );
        s += &format!(
            "#SBATCH --chdir={}\n",
            directive_value(&cwd.to_string_lossy())
        );
        for arg in &self.sbatch_args {
            s += &directive(arg);
        }
        s += "set -u\n";
        s += "shard=$((SLURM_ARRAY_TASK_ID + 1))\n";
        s += &format!(
            "part={}/$(printf 'part-%04d-of-%04d.csv' \"$shard\" {})\n",
            shell_quote(&self.work_dir.to_string_lossy()),
            self.shards
        );
        s += "exec";
        for word in &self.task_command {
            s += " ";
            s += &shell_quote(word);
        }
        if !self.jobs_given {
            s += " --jobs \"${SLURM_CPUS_PER_TASK:-1}\"";
        }
        s += &format!(
            " --quiet --shard \"$shard/{}\" --out \"$part\"\n",
            self.shards
        );
        s
    }

    /// Shards whose parts are complete parts of this sweep.
    fn complete_shards(&self) -> Vec<bool> {
        (1..=self.shards).map(|i| self.part_complete(i)).collect()
    }

    fn part_complete(&self, index: usize) -> bool {
        part::read(&part_path(&self.work_dir, self.shard(index))).is_ok_and(|p| {
            p.manifest.sweep == self.sweep
                && p.manifest.shard == index
                && p.manifest.shards == self.shards
        })
    }

    /// Prepare the work directory: with `resume`, keep the complete parts; otherwise (and for
    /// the incomplete ones) remove what an earlier submission left. Returns the array tasks
    /// to run.
    fn prepare(&self, resume: bool) -> Result<Vec<usize>, SlurmError> {
        std::fs::create_dir_all(self.logs()).map_err(|error| SlurmError::File {
            what: "create",
            path: self.logs(),
            error,
        })?;
        let complete = if resume {
            self.complete_shards()
        } else {
            vec![false; self.shards]
        };
        let mut tasks = Vec::new();
        for (task, done) in complete.iter().enumerate() {
            if *done {
                continue;
            }
            let csv = part_path(&self.work_dir, self.shard(task + 1));
            for file in [part::manifest_path(&csv), csv, self.log_path(task)] {
                match std::fs::remove_file(&file) {
                    Err(error) if error.kind() != std::io::ErrorKind::NotFound => {
                        return Err(SlurmError::File {
                            what: "remove",
                            path: file,
                            error,
                        })
                    }
                    _ => {}
                }
            }
            tasks.push(task);
        }
        Ok(tasks)
    }

    fn part_paths(&self) -> Vec<PathBuf> {
        (1..=self.shards)
            .map(|i| part_path(&self.work_dir, self.shard(i)))
            .collect()
    }
}

/// Why a sweep on Slurm could not be submitted, waited for or merged.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// The working directory cannot be found.
    #[error("the current directory: {0}")]
    CurrentDir(std::io::Error),
    /// A directory or file of the work directory that cannot be made, written or removed.
    #[error("cannot {what} {}: {error}", path.display())]
    File {
        /// `create`, `write` or `remove`.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A Slurm command that cannot be started.
    #[error("cannot run `{program}` ({error}): is Slurm installed and on PATH? (scripts/local-slurm.sh up starts a one-node cluster here)")]
    Spawn {
        /// The command.
        program: String,
        /// Why.
        error: std::io::Error,
    },
    /// A Slurm command that failed.
    #[error("`{command}` failed: {stderr}")]
    Failed {
        /// The command line.
        command: String,
        /// What it said on stderr.
        stderr: String,
    },
    /// `--resume` while the earlier job still runs.
    #[error("--resume: job {0} of this work directory still has tasks queued or running; wait for it or `scancel {0}`")]
    StillRunning(String),
    /// sbatch's answer is no job id.
    #[error("sbatch answered `{0}`, not a job id")]
    NotAJobId(String),
    /// Shards whose parts are not complete after the job.
    #[error("{failed} of {tasks} shard(s) failed (reported above); the complete parts stay in {}: rerun the same command with --resume to run only the failed shards", work_dir.display())]
    ShardsFailed {
        /// How many failed.
        failed: usize,
        /// Of so many run.
        tasks: usize,
        /// The work directory.
        work_dir: PathBuf,
    },
    /// The parts cannot be merged.
    #[error(transparent)]
    Merge(#[from] part::PartError),
}

/// Run `program args`; stdout on success, else an error with stderr.
fn output(program: &str, args: &[&str]) -> Result<String, SlurmError> {
    let out = Command::new(program)
        .args(args)
        .output()
        .map_err(|error| SlurmError::Spawn {
            program: program.to_owned(),
            error,
        })?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(SlurmError::Failed {
            command: format!("{program} {}", args.join(" ")),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_owned(),
        })
    }
}

/// `squeue`'s pending and running tasks of `job`: array index -> state.
fn active_tasks(job: &str) -> Result<BTreeMap<usize, String>, SlurmError> {
    let text = match output("squeue", &["-h", "-r", "-j", job, "-o", "%K|%T"]) {
        Ok(t) => t,
        // A job the controller has forgotten has no active task.
        Err(SlurmError::Failed { stderr, .. }) if stderr.contains("Invalid job id") => {
            String::new()
        }
        Err(e) => return Err(e),
    };
    let mut tasks = BTreeMap::new();
    for line in text.lines() {
        let Some((ids, state)) = line.trim().split_once('|') else {
            continue;
        };
        for id in expand_indices(ids) {
            tasks.insert(id, state.to_owned());
        }
    }
    Ok(tasks)
}

/// `3`, `0-3`, `[0-3%2]`, `1,3`: the indices.
fn expand_indices(text: &str) -> Vec<usize> {
    let text = text.trim().trim_start_matches('[').trim_end_matches(']');
    let text = text.split('%').next().unwrap_or_default();
    let mut out = Vec::new();
    for piece in text.split(',') {
        match piece.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
                    out.extend(a..=b);
                }
            }
            None => out.extend(piece.parse::<usize>().ok()),
        }
    }
    out
}

/// What Slurm says about a finished array task: state, exit code, reason.
fn task_outcome(job: &str, task: usize) -> Option<String> {
    let id = format!("{job}_{task}");
    if let Ok(text) = output("scontrol", &["show", "job", "-o", &id]) {
        let field = |line: &str, key: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(&format!("{key}=")))
                .map(str::to_owned)
        };
        if let Some(line) = text
            .lines()
            .find(|l| field(l, "ArrayTaskId").as_deref() == Some(&task.to_string()))
        {
            let state = field(line, "JobState").unwrap_or_default();
            let exit = field(line, "ExitCode").unwrap_or_default();
            let reason = field(line, "Reason").unwrap_or_default();
            return Some(format!("{state}, exit code {exit}, reason {reason}"));
        }
    }
    let text = output(
        "sacct",
        &["-j", &id, "-n", "-P", "-X", "-o", "State,ExitCode"],
    )
    .ok()?;
    let line = text.lines().next()?;
    let (state, exit) = line.split_once('|')?;
    Some(format!("{state}, exit code {exit}"))
}

fn tail(path: &Path, lines: usize) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    let all: Vec<&str> = text.lines().collect();
    let start = all.len().saturating_sub(lines);
    Some(all[start..].join("\n"))
}

/// Submit, wait, merge. `dry_run` prints the script instead (and returns `None`).
pub fn run(
    job: &SlurmJob,
    resume: bool,
    dry_run: bool,
) -> Result<Option<part::Merged>, SlurmError> {
    let cwd = std::env::current_dir().map_err(SlurmError::CurrentDir)?;
    if dry_run {
        let all: Vec<usize> = (0..job.shards).collect();
        print!("{}", job.script(&all, &cwd));
        return Ok(None);
    }
    let started = Instant::now();
    let job_id_file = job.work_dir.join("job-id");
    if resume {
        if let Ok(previous) = std::fs::read_to_string(&job_id_file) {
            let previous = previous.trim();
            if !previous.is_empty() && !active_tasks(previous).unwrap_or_default().is_empty() {
                return Err(SlurmError::StillRunning(previous.to_owned()));
            }
        }
    }
    let tasks = job.prepare(resume)?;
    let say = |m: String| {
        if !job.quiet {
            eprintln!("harness sweep: {m}");
        }
    };
    if tasks.is_empty() {
        say(format!(
            "every shard of {} is complete already: merging",
            job.work_dir.display()
        ));
    } else {
        let script = job.work_dir.join("job.sh");
        std::fs::write(&script, job.script(&tasks, &cwd)).map_err(|error| SlurmError::File {
            what: "write",
            path: script.clone(),
            error,
        })?;
        let script_text = script.to_string_lossy().into_owned();
        let submitted = output("sbatch", &["--parsable", &script_text])?;
        let id = submitted
            .trim()
            .split(';')
            .next()
            .unwrap_or_default()
            .to_owned();
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
            return Err(SlurmError::NotAJobId(submitted.trim().to_owned()));
        }
        std::fs::write(&job_id_file, format!("{id}\n")).map_err(|error| SlurmError::File {
            what: "write",
            path: job_id_file.clone(),
            error,
        })?;
        let which = if tasks.len() == job.shards {
            format!("all {} shards", job.shards)
        } else {
            let shards: Vec<String> = tasks.iter().map(|t| (t + 1).to_string()).collect();
            format!("shards {} of {}", shards.join(", "), job.shards)
        };
        say(format!(
            "submitted Slurm job {id} (array {}): {which}, {} runs; work directory {}",
            index_list(&tasks),
            job.runs,
            job.work_dir.display()
        ));
        wait(job, &id, &tasks)?;
    }
    let merged = part::merge(&job.part_paths(), &job.out)?;
    say(format!(
        "merged {} runs from {} shards into {} ({:.1} s)",
        merged.runs,
        merged.shards,
        job.out.display(),
        started.elapsed().as_secs_f64()
    ));
    Ok(Some(merged))
}

/// Poll until no task of `tasks` is queued or running; report the ones whose part is not
/// complete.
fn wait(job: &SlurmJob, id: &str, tasks: &[usize]) -> Result<(), SlurmError> {
    let terminal = std::io::stderr().is_terminal() && !job.quiet;
    let mut last_line = String::new();
    let mut errors = 0;
    // A busy controller may not list a job the moment it is submitted: until squeue has
    // shown a task of it (or 30 s passed), an empty queue is not taken as the end.
    let submitted = Instant::now();
    let mut seen = false;
    let mut done = vec![false; job.shards];
    loop {
        let active = match active_tasks(id) {
            Ok(a) => {
                errors = 0;
                a
            }
            Err(e) => {
                errors += 1;
                if errors >= 10 {
                    return Err(e);
                }
                std::thread::sleep(job.poll);
                continue;
            }
        };
        seen |= tasks.iter().any(|t| active.contains_key(t));
        let mut counts = [0usize; 4]; // pending, running, done, failed
        for &task in tasks {
            match active.get(&task).map(String::as_str) {
                Some("PENDING") | Some("CONFIGURING") | Some("REQUEUED") => counts[0] += 1,
                Some(_) => counts[1] += 1,
                None if done[task] || job.part_complete(task + 1) => {
                    done[task] = true;
                    counts[2] += 1;
                }
                // Not listed yet.
                None if !seen => counts[0] += 1,
                None => counts[3] += 1,
            }
        }
        let line = format!(
            "Slurm job {id}: {} pending, {} running, {} done, {} failed (of {} tasks)",
            counts[0],
            counts[1],
            counts[2],
            counts[3],
            tasks.len()
        );
        if line != last_line && !job.quiet {
            if terminal {
                eprint!("\r{line}\x1b[K");
            } else {
                eprintln!("{line}");
            }
            last_line = line;
        }
        if counts[2] == tasks.len() {
            seen = true;
        }
        if !seen && submitted.elapsed().as_secs() >= 30 {
            seen = true; // never listed: take the parts as they are
            continue;
        }
        if counts[0] + counts[1] == 0 {
            break;
        }
        std::thread::sleep(job.poll);
    }
    if terminal {
        eprintln!();
    }
    // A shared file system may show a part a moment after its task left the queue.
    let mut failed: Vec<usize> = tasks
        .iter()
        .copied()
        .filter(|&t| !job.part_complete(t + 1))
        .collect();
    if !failed.is_empty() {
        std::thread::sleep(Duration::from_secs(2));
        failed.retain(|&t| !job.part_complete(t + 1));
    }
    if failed.is_empty() {
        return Ok(());
    }
    for &task in &failed {
        let shard = task + 1;
        let outcome = task_outcome(id, task).unwrap_or_else(|| {
            "Slurm keeps no record of it (cancelled before it started, or purged)".into()
        });
        let log = job.log_path(task);
        eprintln!(
            "harness sweep: shard {shard}/{} (array task {id}_{task}) failed: {outcome}",
            job.shards
        );
        match tail(&log, 8) {
            Some(text) if !text.trim().is_empty() => {
                eprintln!("  its log {} ends:", log.display());
                for l in text.lines() {
                    eprintln!("    {l}");
                }
            }
            Some(_) => eprintln!("  its log {} is empty", log.display()),
            None => eprintln!("  no log at {}: the task did not start", log.display()),
        }
    }
    Err(SlurmError::ShardsFailed {
        failed: failed.len(),
        tasks: tasks.len(),
        work_dir: job.work_dir.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_lists_and_their_expansion() {
        assert_eq!(index_list(&[0, 1, 2, 3]), "0-3");
        assert_eq!(index_list(&[1, 3]), "1,3");
        assert_eq!(index_list(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
        assert_eq!(expand_indices("[0-3%2]"), vec![0, 1, 2, 3]);
        assert_eq!(expand_indices("1,3"), vec![1, 3]);
        assert_eq!(expand_indices("7"), vec![7]);
        assert_eq!(expand_indices("N/A"), Vec::<usize>::new());
    }

    #[test]
    fn default_shards_follow_the_runs() {
        assert_eq!(default_shards(1), 1);
        assert_eq!(default_shards(12), 3);
        assert_eq!(default_shards(13), 4);
        assert_eq!(default_shards(1_000_000), MAX_DEFAULT_SHARDS);
    }

    #[test]
    fn words_are_quoted_for_the_shell() {
        assert_eq!(shell_quote("--set"), "--set");
        assert_eq!(shell_quote("K=-1,-0.5"), "K=-1,-0.5");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
        assert_eq!(shell_quote(""), "''");
    }
}
