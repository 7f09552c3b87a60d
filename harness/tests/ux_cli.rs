//! The command line as a new user meets it: String outputs, closed pipes, negative option
//! values, exit status 2 for every command-line mistake, archive size limits (zip bombs made
//! here), Model Exchange FMUs, the wrong FMU as the controller, setup errors that write no
//! output, the default FMU from a subdirectory, and `bench` saying what it skips.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap

mod importer_support;
mod robust_support;
mod support;

use std::ffi::OsStr;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use importer_support::{feedthrough_fmu, with_model_description};
use robust_support::Sandbox;
use support::{controller_fmu, workspace};

fn harness(args: &[&OsStr], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn string_outputs_are_left_out_of_the_result_with_one_note() {
    let sandbox = Sandbox::new();
    let out = sandbox.work().join("out.csv");
    let output = sandbox.harness_leaving_only(
        &[
            "simulate".as_ref(),
            feedthrough_fmu().as_os_str(),
            "--output-file".as_ref(),
            out.as_os_str(),
        ],
        &["work/out.csv"],
    );
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert_eq!(stderr.matches("String_output").count(), 1, "{stderr}");
    assert!(stderr.contains("left out of the result"), "{stderr}");
    let csv = std::fs::read_to_string(&out).unwrap();
    // fmpy's Recorder: Real, Integer, Boolean columns in model order, no String column.
    assert_eq!(
        csv.lines().next().unwrap(),
        "\"time\",\"Float64_continuous_output\",\"Float64_discrete_output\",\"Float64_parameter_sum\",\"Int32_output\",\"Boolean_output\""
    );
    assert_eq!(csv.lines().count(), 22);
    // Named explicitly, as fmpy does with it: left out too.
    let output = sandbox.harness(&[
        "simulate".as_ref(),
        feedthrough_fmu().as_os_str(),
        "--output-variable".as_ref(),
        "String_output".as_ref(),
        "--output-variable".as_ref(),
        "Int32_output".as_ref(),
    ]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(text(&output.stdout).starts_with("\"time\",\"Int32_output\"\n"));
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    let sandbox = Sandbox::new();
    let script = r#"
"$H" simulate "$F" --stop-time 2000 --output-interval 0.001 2>&1 | head -1
echo "status ${PIPESTATUS[0]}"
"$H" info "$F" | head -c 10 >/dev/null
echo "status ${PIPESTATUS[0]}"
"#;
    let output = Command::new("bash")
        .arg("-c")
        .arg(script)
        .env("H", env!("CARGO_BIN_EXE_harness"))
        .env("F", feedthrough_fmu())
        .env("TMPDIR", sandbox.tmp())
        .output()
        .unwrap();
    let stdout = text(&output.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    // The one line `head` shows: the note about String_output (stderr comes first).
    assert!(lines[0].contains("String_output"), "{stdout}");
    // Killed by SIGPIPE (128 + 13) as CLI tools are; no panic (status 101), no message.
    assert_eq!(lines[1], "status 141", "{stdout}");
    assert!(!stdout.contains("panicked"), "{stdout}");
    assert!(
        lines[2] == "status 141" || lines[2] == "status 0",
        "{stdout}"
    );
    assert!(text(&output.stderr).is_empty(), "{}", text(&output.stderr));
    let left: Vec<_> = std::fs::read_dir(sandbox.tmp()).unwrap().collect();
    assert!(left.is_empty(), "the unpacked FMU is removed: {left:?}");
}

#[test]
fn negative_numbers_are_option_values() {
    let dir = tempfile::tempdir().unwrap();
    let output = harness(
        &[
            "simulate".as_ref(),
            feedthrough_fmu().as_os_str(),
            "--start-time".as_ref(),
            "-1".as_ref(),
            "--stop-time".as_ref(),
            "-0.5".as_ref(),
            "--output-interval".as_ref(),
            "0.25".as_ref(),
        ],
        dir.path(),
    );
    assert!(output.status.success(), "{}", text(&output.stderr));
    let times: Vec<String> = text(&output.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_owned())
        .collect();
    assert_eq!(times, ["-1.0", "-0.75", "-0.5"]);
}

#[test]
fn every_command_line_mistake_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = workspace().join("models/scenarios/fig2_2_parallel_particle.toml");
    let sweep = |extra: &[&str]| {
        let mut args: Vec<&OsStr> = vec!["sweep".as_ref(), scenario.as_os_str()];
        args.extend(extra.iter().map(OsStr::new));
        harness(&args, dir.path())
    };
    for (extra, says) in [
        (&["--seeds", "abc"][..], "`abc` is not a seed"),
        (&["--seeds", "1..3", "--shard", "3/2"][..], "expected I/M"),
        (
            &["--seeds", "1..3", "--jobs", "0"][..],
            "at least one worker",
        ),
        (
            &["--seeds", "1..3", "--jobs", "two"][..],
            "number of worker threads",
        ),
        (
            &["--seeds", "1..3", "--set", "Kq=1"][..],
            "unknown setting `Kq`",
        ),
        (
            &["--seeds", "1..3", "--set", "K"][..],
            "expected NAME=V1,V2",
        ),
    ] {
        let output = sweep(extra);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(says), "{extra:?}: {stderr}");
        assert!(
            stderr.contains(&format!("'{}'", extra[extra.len() - 1])),
            "{stderr}"
        );
    }
    let output = harness(
        &[
            "simulate".as_ref(),
            "--stop-time".as_ref(),
            "x".as_ref(),
            "a.fmu".as_ref(),
        ],
        dir.path(),
    );
    assert_eq!(output.status.code(), Some(2));
}

/// A zip with `entries` (name, bytes), deflated.
fn zip_with(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(true);
    for (name, bytes) in entries {
        zip.start_file(*name, opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// Overwrite the uncompressed size (u32 little endian) of every entry header, local and
/// central, whose name is `name`: an archive that lies about what it inflates to.
fn lie_about_size(path: &Path, name: &str, size: u32) {
    let mut bytes = std::fs::read(path).unwrap();
    let n = name.len();
    let mut i = 0;
    while i + 4 <= bytes.len() {
        match &bytes[i..i + 4] {
            b"PK\x03\x04" if bytes.get(i + 30..i + 30 + n) == Some(name.as_bytes()) => {
                bytes[i + 22..i + 26].copy_from_slice(&size.to_le_bytes());
            }
            b"PK\x01\x02" if bytes.get(i + 46..i + 46 + n) == Some(name.as_bytes()) => {
                bytes[i + 24..i + 28].copy_from_slice(&size.to_le_bytes());
            }
            _ => {}
        }
        i += 1;
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn oversized_archives_are_refused_before_they_fill_memory_or_disk() {
    let sandbox = Sandbox::new();
    let xml = {
        let mut z = zip::ZipArchive::new(std::fs::File::open(feedthrough_fmu()).unwrap()).unwrap();
        let mut entry = z.by_name("modelDescription.xml").unwrap();
        let mut s = String::new();
        std::io::Read::read_to_string(&mut entry, &mut s).unwrap();
        s
    };
    // 41 MiB of model description (a comment of spaces): about 40 kB zipped.
    let mut huge = xml.clone().into_bytes();
    huge.extend_from_slice(b"<!--");
    huge.resize(huge.len() + (41 << 20), b' ');
    huge.extend_from_slice(b"-->\n");
    let bomb = sandbox.fmu("md_bomb.fmu");
    zip_with(&bomb, &[("modelDescription.xml", &huge)]);
    assert!(std::fs::metadata(&bomb).unwrap().len() < 1 << 20);
    for command in ["info", "simulate"] {
        let output = sandbox.harness_leaving_only(&[command.as_ref(), bomb.as_os_str()], &[]);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{command}: {stderr}");
        assert!(
            stderr.contains("40.0 MiB a model description may have"),
            "{command}: {stderr}"
        );
    }

    // 20 MiB of zeros in resources/ under a 10 MiB cap: refused from the declared size.
    let zeros = vec![0u8; 20 << 20];
    let big = sandbox.fmu("big.fmu");
    zip_with(
        &big,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("resources/zeros.bin", &zeros),
        ],
    );
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["simulate".as_ref(), big.as_os_str()])
        .env("TMPDIR", sandbox.tmp())
        .env("HARNESS_MAX_UNPACKED", "10M")
        .output()
        .unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("declares 20.0 MiB unpacked, more than the limit of 10.0 MiB"),
        "{stderr}"
    );
    assert!(stderr.contains("HARNESS_MAX_UNPACKED"), "{stderr}");

    // The same entry declaring 100 bytes: refused as it inflates, nothing left behind.
    lie_about_size(&big, "resources/zeros.bin", 100);
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["simulate".as_ref(), big.as_os_str()])
        .env("TMPDIR", sandbox.tmp())
        .env("HARNESS_MAX_UNPACKED", "10M")
        .output()
        .unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains("inflates beyond the limit of 10.0 MiB")
            || stderr.contains("resources/zeros.bin"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(sandbox.tmp()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    // A bad limit is an error naming the variable.
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["simulate".as_ref(), feedthrough_fmu().as_os_str()])
        .env("HARNESS_MAX_UNPACKED", "lots")
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output.stderr).contains("HARNESS_MAX_UNPACKED=\"lots\""));
}

#[test]
fn a_model_exchange_fmu_is_described_and_simulate_asks_for_co_simulation() {
    let sandbox = Sandbox::new();
    let me = with_model_description(feedthrough_fmu(), &sandbox.fmu("me.fmu"), |xml| {
        let start = xml.find("<CoSimulation").unwrap();
        let end = start + xml[start..].find("/>").unwrap() + 2;
        format!(
            "{}<ModelExchange modelIdentifier=\"Feedthrough\"/>{}",
            &xml[..start],
            &xml[end..]
        )
    });
    let output = sandbox.harness_leaving_only(&["info".as_ref(), me.as_os_str()], &[]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{}", text(&output.stderr));
    // `fmpy info` says "FMI Type  Model Exchange" for this file.
    assert!(
        stdout.contains("FMI type                  Model Exchange\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Interfaces                ModelExchange\n"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Model identifier          Feedthrough\n"),
        "{stdout}"
    );
    assert!(stdout.contains("need a co-simulation FMU"), "{stdout}");
    assert!(!stdout.contains("Capabilities"), "{stdout}");
    assert!(stdout.contains("String_output"), "{stdout}");
    let output = sandbox.harness_leaving_only(&["simulate".as_ref(), me.as_os_str()], &[]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("Model Exchange only") && stderr.contains("co-simulation"),
        "{stderr}"
    );
    // And a co-simulation FMU says so.
    let output = sandbox.harness(&["info".as_ref(), feedthrough_fmu().as_os_str()]);
    assert!(text(&output.stdout).contains("FMI type                  Co-Simulation\n"));
}

fn particle_scenario(dir: &Path, count: usize, fmu: Option<&Path>) -> PathBuf {
    let initial: Vec<String> = (0..count)
        .map(|k| format!("{{ x = {}.0, y = 0.0, course = 0.0 }}", 3 * k))
        .collect();
    let path = dir.join("p.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"p\"\nplant = \"particle\"\nduration = 1.0\n[particle]\norder = 1\n[vehicles]\ncount = {count}\ninitial = [{}]\n[controller]\nbackend = \"fmu\"\n{}",
            initial.join(", "),
            fmu.map_or(String::new(), |f| format!("fmu = \"{}\"\n", f.display()))
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_wrong_controller_fmu_is_named_and_no_output_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = particle_scenario(dir.path(), 3, Some(feedthrough_fmu()));
    let out = dir.path().join("out");
    let output = harness(
        &[
            "run".as_ref(),
            scenario.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
        dir.path(),
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("this is not the formation controller: no variable `nbr[1].x`"),
        "{stderr}"
    );
    assert!(!out.exists(), "a setup error writes no output folder");
}

#[test]
fn more_vehicles_than_fmu_slots_is_a_setup_error_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("FC2.fmu");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(workspace())
        .args([
            "run",
            "--release",
            "--quiet",
            "-p",
            "controller_fmu",
            "--bin",
            "pack",
            "--",
            "--max-vehicles",
            "2",
            "--out",
        ])
        .arg(&small)
        .status()
        .unwrap();
    assert!(status.success());
    let scenario = particle_scenario(dir.path(), 4, Some(&small));
    let out = dir.path().join("out");
    let output = harness(
        &[
            "run".as_ref(),
            scenario.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ],
        dir.path(),
    );
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("1 neighbour slots but every vehicle"),
        "{stderr}"
    );
    assert!(stderr.contains("--max-vehicles 4"), "{stderr}");
    assert!(!out.exists(), "a setup error writes no output folder");
}

#[test]
fn the_default_fmu_is_found_from_a_subdirectory_of_the_project() {
    controller_fmu();
    let dir = tempfile::tempdir().unwrap();
    let scenario = particle_scenario(dir.path(), 3, None);
    let out = dir.path().join("out");
    // The test runs in the harness crate: a subdirectory of the project.
    let sub = workspace().join("harness/src");
    let output = harness(
        &[
            "run".as_ref(),
            scenario.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "-q".as_ref(),
        ],
        &sub,
    );
    assert!(output.status.success(), "{}", text(&output.stderr));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("FormationController.fmu"), "{summary}");
}

#[test]
fn bench_says_when_it_skips_the_fmpy_section() {
    controller_fmu();
    let output = harness(
        &[
            "bench".as_ref(),
            "--quick".as_ref(),
            "--section".as_ref(),
            "fmpy".as_ref(),
            "--python".as_ref(),
            "/nonexistent/python".as_ref(),
        ],
        &workspace().join("harness"),
    );
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(
            "harness bench: the Fmpy section is skipped: /nonexistent/python cannot be run"
        ),
        "{stderr}"
    );
}

#[test]
fn the_divergence_message_names_the_integrator_in_use() {
    let dir = tempfile::tempdir().unwrap();
    // A neighbour that jumps to 1e308 m after 0.2 s: the estimates overflow whatever the
    // integrator, and the message must name the one flown.
    let input = dir.path().join("in.csv");
    let mut csv = String::from(
        "time,x,y,course,speed,turn_rate,depth,nbr[1].x,nbr[1].y,nbr[1].course,nbr[1].valid\n",
    );
    for i in 0..=10 {
        let t = f64::from(i) * 0.05;
        let far = if t >= 0.2 { "1e308" } else { "3.0" };
        csv.push_str(&format!("{t},{t},0.0,0.0,1.0,0.0,1.0,{far},{far},0.0,1\n"));
    }
    std::fs::write(&input, csv).unwrap();
    for (integrator, says) in [("1", "forward Euler"), ("2", "the exact discretisation")] {
        let output = harness(
            &[
                "simulate".as_ref(),
                controller_fmu().as_os_str(),
                "--input-file".as_ref(),
                input.as_os_str(),
                "--stop-time".as_ref(),
                "0.5".as_ref(),
                "--output-interval".as_ref(),
                "0.05".as_ref(),
                "--start-value".as_ref(),
                "use_observer=true".as_ref(),
                "--start-value".as_ref(),
                format!("observer_integrator={integrator}").as_ref(),
            ],
            dir.path(),
        );
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("the controller diverged"), "{stderr}");
        assert!(stderr.contains(says), "integrator {integrator}: {stderr}");
    }
}
