"""libcosim (the Open Simulation Platform's master, through libcosimpy 0.0.6) runs the SSP
system `harness export` writes, and agrees with `harness run` of the same scenario.

libcosim's fixed-step algorithm is Jacobi: every component steps from t on the values
transferred at t, and outputs are transferred after all have stepped (and once after the
initialisation). `harness run` with `[coupling] mode = "jacobi"` is that algorithm, so every
signal the harness logs must equal libcosim's observation of the same quantity to 1e-9:

- the true and measured state and the actuator positions of every boat at t: the fleet
  FMU's outputs after the step that ends at t;
- the commands in force at t (flown over [t, t + h)): the controller outputs after the step
  that ends at t, i.e. those computed from the samples at t - h. At t = duration the harness
  logs the commands flown over the last period, the outputs after the step ending at t - h;
- the order estimate, the gain and the neighbour estimates logged at t: the harness logs
  what the controllers computed in their step from t, libcosim shows it after that step,
  at t + h (at t = duration: the last step, the same as at t - h + h).

libcosim observes nothing before its first step, so the comparison of the plant's outputs
starts at t = h; the row t = 0 is the scenario's initial state on both sides.

The same comparison against the harness's default (sequential) coupling must fail by far:
that run flies every command one period earlier. The final order parameter of both
couplings, and the run times of libcosim and the harness, are printed (pytest -s) and
written to the directory in $FORMATION_LIBCOSIM_FIGURES when that is set.

The README's libcosimpy script is run as printed there.

Needs libcosimpy 0.0.6 (scripts/libcosim-venv.sh installs it; scripts/test.sh calls that),
the harness binary and the packed controller and fleet FMUs.
"""

import csv
import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

if os.environ.get("CI") == "true":
    import libcosimpy  # noqa: F401  (under CI a missing libcosimpy is a failure)
else:
    pytest.importorskip("libcosimpy")

from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

from conftest import REPO_ROOT as ROOT, target_dir  # noqa: E402

HARNESS = target_dir() / "release" / "harness"
FLEET_FMU = target_dir() / "fmu" / "SubmarineFleet.fmu"

REAL, BOOLEAN = CosimVariableType.REAL.value, CosimVariableType.BOOLEAN.value
INPUT, OUTPUT = CosimVariableCausality.INPUT.value, CosimVariableCausality.OUTPUT.value

SCENARIOS = ["default", "fig4_3_circular_sub"]
TOLERANCE = 1e-9

TRUE = ["x", "y", "depth", "roll", "pitch", "yaw", "course", "speed", "turn_rate"]
MEASURED = ["x", "y", "depth", "course", "speed", "turn_rate"]
ACTUATORS = [("act_thrust", "thrust"), ("act_rudder", "rudder"), ("act_elevator", "elevator")]
COMMANDS = ["turn_rate_cmd", "steer_cmd", "elevator_cmd", "thrust_cmd"]
ESTIMATES = [("order_estimate", "order_estimate"), ("K_effective", "K_effective")]
NEIGHBOUR = [("est_x", "est_x"), ("est_y", "est_y"), ("est_s", "est_s"), ("est_v", "est_v"),
             ("est_rel_course", "rel_course")]


@pytest.fixture(scope="module")
def fleet_fmu(cargo_bin, controller_fmu):
    """The fleet FMU, packed when missing (scripts/test.sh packs it before pytest)."""
    if not FLEET_FMU.is_file():
        cargo_bin("plant_fmu", "pack_fleet")
    assert FLEET_FMU.is_file(), f"pack did not write {FLEET_FMU}"
    return FLEET_FMU


def harness(*args, cwd=ROOT):
    if not HARNESS.is_file():
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "harness", "--bin",
                        "harness"], cwd=ROOT, check=True)
    result = subprocess.run([str(HARNESS), *map(str, args)], cwd=cwd, capture_output=True,
                            text=True)
    assert result.returncode == 0, f"harness {' '.join(map(str, args))}:\n{result.stderr}"
    return result


def with_coupling(text: str, mode: str) -> str:
    """The scenario text with `[coupling] mode = MODE`."""
    text, count = re.subn(r'(?m)^mode = "\w+"', f'mode = "{mode}"', text)
    if count == 0:
        text += f'\n[coupling]\nmode = "{mode}"\n'
    return text


def run_harness(name: str, mode: str, out: Path) -> dict:
    """`harness run` of models/scenarios/NAME.toml with the controller FMU and the coupling
    MODE; its timeseries by (time, vehicle) and its summary."""
    source = (ROOT / "models" / "scenarios" / f"{name}.toml").read_text()
    scenario = out / f"{name}_{mode}.toml"
    # Paths in a scenario are relative to its file: name the vehicle file absolutely here.
    source = re.sub(r'(?m)^vehicle = "([^"]+)"',
                    lambda m: f'vehicle = "{(ROOT / "models" / "scenarios" / m.group(1)).resolve()}"',
                    source)
    scenario.write_text(with_coupling(source, mode))
    run_dir = out / f"run_{name}_{mode}"
    harness("run", scenario, "--out", run_dir, "--controller", "fmu", "--quiet",
            "--log-neighbours")
    with open(run_dir / "timeseries.csv", newline="") as f:
        rows = {(float(r["time"]), int(r["vehicle"])): r for r in csv.DictReader(f)}
    # The per-neighbour estimates are in neighbours.csv, one row per (time, vehicle, slot in
    # use) in slot order: slot j of vehicle k is its j-th row at that time.
    slots = {}
    with open(run_dir / "neighbours.csv", newline="") as f:
        for r in csv.DictReader(f):
            key = (float(r["time"]), int(r["vehicle"]))
            slots[key] = slots.get(key, 0) + 1
            for c, _ in NEIGHBOUR:
                rows[key][f"nbr{slots[key]}_{c}"] = r[c]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["coupling"] == mode
    return dict(rows=rows, summary=summary)


def export(name: str, out: Path) -> Path:
    harness("export", ROOT / "models" / "scenarios" / f"{name}.toml", "--out", out)
    return out


def run_libcosim(ssp: Path, vehicles: int, steps: int) -> dict:
    """Step the exported system STEPS times; after every step read every fleet output and
    controller output with a last-value observer. Returns per slave and variable the list
    of values after step 1..STEPS, the wall time, and the part of it spent in libcosim's
    steps (the rest is Python reading every output)."""
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    slaves = {"fleet": execution.slave_index_from_instance_name("fleet")}
    for k in range(1, vehicles + 1):
        slaves[f"controller_{k}"] = execution.slave_index_from_instance_name(f"controller_{k}")
    assert None not in slaves.values(), slaves
    reals, booleans = {}, {}
    for slave, index in slaves.items():
        variables = execution.slave_variables(index)
        reals[slave] = [(v.name.decode(), v.reference) for v in variables
                        if v.type == REAL and v.causality in (INPUT, OUTPUT)]
        booleans[slave] = [(v.name.decode(), v.reference) for v in variables
                           if v.type == BOOLEAN and v.causality == OUTPUT]
    values = {slave: {name: [] for name, _ in reals[slave] + booleans[slave]} for slave in slaves}
    times = []
    started = time.perf_counter()
    stepping = 0.0
    for _ in range(steps):
        before = time.perf_counter()
        assert execution.step(), "libcosim step failed"
        stepping += time.perf_counter() - before
        times.append(execution.status().current_time)
        for slave, index in slaves.items():
            for kind, read in ((reals, observer.last_real_values),
                               (booleans, observer.last_boolean_values)):
                if kind[slave]:
                    got = read(index, [r for _, r in kind[slave]])
                    for (name, _), v in zip(kind[slave], got):
                        values[slave][name].append(v)
    wall = time.perf_counter() - started
    return dict(values=values, times=times, wall=wall, stepping=stepping)


def differences(h: dict, cosim: dict, vehicles: int, steps: int, dt: float):
    """Per signal group, the largest |harness - libcosim| over every row; and the number of
    values compared."""
    worst = {}
    compared = 0

    def see(group, a, b):
        nonlocal compared
        d = abs(float(a) - float(b))
        if math.isnan(d):
            d = math.inf
        worst[group] = max(worst.get(group, 0.0), d)
        compared += 1

    fleet = cosim["values"]["fleet"]
    rate = round(1 / dt)
    for n in range(0, steps + 1):
        # The harness's time is tick / physics_hz; n / control_hz is the same double.
        t = n / rate
        for k in range(vehicles):
            row = h["rows"][(t, k)]
            veh = f"veh[{k + 1}]"
            ctrl = cosim["values"][f"controller_{k + 1}"]
            if n >= 1:
                after = n - 1  # index of the step ending at t
                for c in TRUE:
                    see("true state", row[c], fleet[f"{veh}.true_{c}"][after])
                for c in MEASURED:
                    see("measured", row[f"meas_{c}"], fleet[f"{veh}.{c}"][after])
                see("measured", row["meas_valid"], int(fleet[f"{veh}.valid"][after]))
                for c, v in ACTUATORS:
                    see("actuators", row[c], fleet[f"{veh}.{v}"][after])
                # Commands in force at t: outputs after the step ending at t (at t = duration,
                # the ones flown over the last period).
                source = after if n < steps else after - 1
                for c in COMMANDS:
                    see("commands", row[c], ctrl[c][source])
            # What the controllers computed in their step from t, seen after it.
            computed = n if n < steps else n - 1
            for c, v in ESTIMATES:
                see("controller outputs", row[c], ctrl[v][computed])
            for j in range(1, vehicles):
                for c, v in NEIGHBOUR:
                    see("neighbour estimates", row[f"nbr{j}_{c}"], ctrl[f"nbr[{j}].{v}"][computed])
    return worst, compared


def order_parameter(courses):
    c = sum(math.cos(x) for x in courses) / len(courses)
    s = sum(math.sin(x) for x in courses) / len(courses)
    return math.hypot(c, s)


def readme_script() -> str:
    text = (ROOT / "README.md").read_text()
    match = re.search(r"<!-- libcosim script -->\s*```python\n(.*?)```", text, re.S)
    assert match, "README.md has no libcosimpy script after <!-- libcosim script -->"
    return match.group(1)


@pytest.fixture(scope="module")
def figures():
    collected = {}
    yield collected
    print("\nlibcosim vs harness:", json.dumps(collected, indent=2))
    out = os.environ.get("FORMATION_LIBCOSIM_FIGURES")
    if out:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "libcosim.json").write_text(json.dumps(collected, indent=2) + "\n")


@pytest.mark.parametrize("name", SCENARIOS)
def test_libcosim_equals_harness_jacobi(name, tmp_path, controller_fmu, fleet_fmu, figures):
    ssp = export(name, tmp_path / "ssp")
    assert (ssp / f"{name}.ssp").is_file()
    jacobi = run_harness(name, "jacobi", tmp_path)
    sequential = run_harness(name, "sequential", tmp_path)
    s = jacobi["summary"]
    vehicles, dt = s["vehicles"], 1.0 / s["rates_hz"]["control"]
    assert s["rates_hz"]["log"] == s["rates_hz"]["control"]
    steps = round(s["duration_s"] / dt)
    # libcosim loads the directory holding SystemStructure.ssd, or the zipped .ssp.
    source = ssp if name == "default" else ssp / f"{name}.ssp"
    cosim = run_libcosim(source, vehicles, steps)
    assert cosim["times"] == [n * round(dt * 1e9) for n in range(1, steps + 1)]

    worst, compared = differences(jacobi, cosim, vehicles, steps, dt)
    assert compared > 100_000, compared
    assert set(worst) == {"true state", "measured", "actuators", "commands",
                          "controller outputs", "neighbour estimates"}
    for group, d in worst.items():
        assert d <= TOLERANCE, f"{name}: {group} differs by {d}"

    # Swapping the coupling breaks the agreement by far.
    swapped, _ = differences(sequential, cosim, vehicles, steps, dt)
    assert swapped["true state"] > 1e-3, swapped
    assert swapped["commands"] > 1e-3, swapped

    fleet = cosim["values"]["fleet"]
    final = order_parameter([fleet[f"veh[{k}].true_course"][-1] for k in range(1, vehicles + 1)])
    m_j, m_s = jacobi["summary"]["metrics"], sequential["summary"]["metrics"]
    assert abs(final - m_j["order_parameter_final"]) < 1e-9
    figures[name] = dict(
        max_difference_jacobi=worst,
        max_difference_sequential=swapped,
        values_compared=compared,
        order_parameter_final=dict(libcosim=final, harness_jacobi=m_j["order_parameter_final"],
                                   harness_sequential=m_s["order_parameter_final"]),
        center_spread_final_m=dict(harness_jacobi=m_j["center_spread_final_m"],
                                   harness_sequential=m_s["center_spread_final_m"]),
        time_to_order_0_99_s=dict(harness_jacobi=m_j["time_to_order_0_99_s"],
                                  harness_sequential=m_s["time_to_order_0_99_s"]),
        wall_s=dict(libcosim_steps=cosim["stepping"], libcosim_with_reads=cosim["wall"],
                    harness_jacobi=jacobi["summary"]["wall_time_s"],
                    harness_sequential=sequential["summary"]["wall_time_s"]),
    )


def test_readme_script_runs_and_prints_the_harness_positions(tmp_path, controller_fmu,
                                                             fleet_fmu):
    """The README's script, run as printed from a directory holding out/ssp/default, prints
    the five boats' true positions that `harness run` (Jacobi) logs."""
    export("default", tmp_path / "out" / "ssp" / "default")
    result = subprocess.run([sys.executable, "-c", readme_script()], cwd=tmp_path,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    lines = [line.split() for line in result.stdout.splitlines()]
    assert len(lines) == 2400
    jacobi = run_harness("default", "jacobi", tmp_path)
    worst = 0.0
    for n, line in enumerate(lines, start=1):
        t = float(line[0])
        assert abs(t - n * 0.05) < 1e-9
        for k in range(5):
            row = jacobi["rows"][(n / 20, k)]
            worst = max(worst, abs(float(line[1 + 2 * k]) - float(row["x"])),
                        abs(float(line[2 + 2 * k]) - float(row["y"])))
    assert worst <= TOLERANCE, worst
