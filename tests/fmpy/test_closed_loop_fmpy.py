"""The closed loop through fmpy's own FMU2Slave API equals `harness run` to 1e-9.

An independent master written here: five second-order particles (2.5) integrated with
classical RK4 in Python, one instance of the controller FMU per vehicle driven by fmpy, on
the schedule `harness run` documents (integer ticks at the physics rate; per control tick:
measure, set inputs, doStep(t, h), get outputs, hand the commands (delayed by `latency`
control periods) to the plant; log before the physics step). Its trajectories must equal
the harness's timeseries.csv on the same scenario: this is the proof that the harness's
ordering, rates and value handling are right.

Needs the harness binary (target/release/harness) and the packed FMU
(target/fmu/FormationController.fmu), both under $CARGO_TARGET_DIR when that is set;
scripts/test.sh builds them before pytest.
"""

import csv
import math
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
if not TARGET.is_absolute():
    TARGET = ROOT / TARGET
HARNESS = TARGET / "release" / "harness"
FMU = TARGET / "fmu" / "FormationController.fmu"

PHYSICS_HZ = 100
CONTROL_HZ = 20
LOG_HZ = 10
DURATION = 30.0
SPEED = 1.0
INITIAL = [  # x, y, course, turn_rate
    (0.0, 0.0, 0.3, 0.0),
    (3.0, -1.0, 2.0, 0.1),
    (-2.0, 4.0, -1.2, 0.0),
    (5.0, 5.0, 2.9, -0.2),
    (1.0, -4.0, -2.5, 0.05),
]

CASES = {
    "circular_exact_observer": dict(
        latency=0,
        parameters=dict(formation=2, use_observer=True, observer_integrator=2, K=1.0, Kp=1.0,
                        omega0=0.25, K1=10.0, K2=100.0),
    ),
    "parallel_euler_observer_scheduled_latency1": dict(
        latency=1,
        parameters=dict(formation=1, use_observer=True, observer_integrator=1, Kp=1.0,
                        K1=10.0, K2=100.0, gain_schedule=True, schedule_slope=9.99,
                        schedule_offset=-10.0),
    ),
}


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def write_scenario(path, name, case):
    lines = [
        f'name = "{name}"',
        'plant = "particle"',
        f"duration = {DURATION!r}",
        "seed = 0",
        "[particle]",
        "order = 2",
        f"speed = {SPEED!r}",
        "[vehicles]",
        f"count = {len(INITIAL)}",
        "initial = [",
    ]
    for x, y, c, w in INITIAL:
        lines.append(f"  {{ x = {x!r}, y = {y!r}, course = {c!r}, turn_rate = {w!r} }},")
    lines += [
        "]",
        "[controller]",
        'backend = "fmu"',
        f'fmu = "{FMU}"',
        f"latency = {case['latency']}",
        "[controller.parameters]",
    ]
    lines += [f"{k} = {toml_value(v)}" for k, v in case["parameters"].items()]
    lines += [
        "[rates]",
        f"physics_hz = {PHYSICS_HZ}",
        "autopilot_hz = 50",
        f"control_hz = {CONTROL_HZ}",
        f"mocap_hz = {CONTROL_HZ}",
        f"log_hz = {LOG_HZ}",
    ]
    path.write_text("\n".join(lines) + "\n")


def rk4_step(state, u, dt):
    """One classical RK4 step of (2.5) at speed SPEED with the turn acceleration u held."""

    def f(s):
        x, y, course, turn_rate = s
        return (SPEED * math.cos(course), SPEED * math.sin(course), turn_rate, u)

    def add(s, k, a):
        return tuple(si + a * ki for si, ki in zip(s, k))

    k1 = f(state)
    k2 = f(add(state, k1, dt / 2))
    k3 = f(add(state, k2, dt / 2))
    k4 = f(add(state, k3, dt))
    return tuple(s + dt / 6 * (a + 2 * b + 2 * c + d) for s, a, b, c, d in zip(state, k1, k2, k3, k4))


def fly_with_fmpy(case):
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    slots = sum(1 for v in md.modelVariables if v.name.startswith("nbr[") and v.name.endswith("].x"))
    unzipped = extract(str(FMU))
    n = len(INITIAL)
    try:
        instances = []
        for k in range(n):
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                            modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName=f"vehicle{k}")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0, stopTime=DURATION)
            for name, value in case["parameters"].items():
                if types[name] == "Real":
                    fmu.setReal([vr[name]], [float(value)])
                elif types[name] == "Integer":
                    fmu.setInteger([vr[name]], [int(value)])
                else:
                    fmu.setBoolean([vr[name]], [bool(value)])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            instances.append(fmu)

        states = [tuple(s) for s in INITIAL]
        steer = [0.0] * n  # neutral command before the first delayed one
        queue = []
        control_every = PHYSICS_HZ // CONTROL_HZ
        log_every = PHYSICS_HZ // LOG_HZ
        total = round(DURATION * PHYSICS_HZ)
        h = control_every / PHYSICS_HZ
        dt = 1.0 / PHYSICS_HZ
        log = {}
        out_names = ["turn_rate_cmd", "steer_cmd"]
        for tick in range(total + 1):
            t = tick / PHYSICS_HZ
            last = tick == total
            if tick % control_every == 0 and not last:
                measured = list(states)  # exact motion capture for particles
                outputs = []
                for k, fmu in enumerate(instances):
                    x, y, course, turn_rate = measured[k]
                    fmu.setReal([vr[s] for s in ("x", "y", "course", "speed", "turn_rate", "depth")],
                                [x, y, course, SPEED, turn_rate, 0.0])
                    others = [measured[j] for j in range(n) if j != k]
                    names, values, valid_vrs, valid = [], [], [], []
                    for j in range(slots):
                        if j < len(others):
                            ox, oy, oc, _ = others[j]
                            ok = True
                        else:
                            ox, oy, oc, ok = 0.0, 0.0, 0.0, False
                        names += [f"nbr[{j + 1}].x", f"nbr[{j + 1}].y", f"nbr[{j + 1}].course"]
                        values += [ox, oy, oc]
                        valid_vrs.append(vr[f"nbr[{j + 1}].valid"])
                        valid.append(ok)
                    fmu.setReal([vr[s] for s in names], values)
                    fmu.setBoolean(valid_vrs, valid)
                    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                    outputs.append(fmu.getReal([vr[s] for s in out_names]))
                queue.append([o[1] for o in outputs])
                if len(queue) > case["latency"]:
                    steer = queue.pop(0)
            if tick % log_every == 0:
                for k in range(n):
                    log[(tick, k)] = states[k] + (steer[k],)
            if last:
                break
            states = [rk4_step(states[k], steer[k], dt) for k in range(n)]
        for fmu in instances:
            fmu.terminate()
            fmu.freeInstance()
        return log
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def run_harness(scenario, out):
    result = subprocess.run([str(HARNESS), "run", str(scenario), "--out", str(out), "--quiet"],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, f"harness run failed:\n{result.stdout}\n{result.stderr}"
    rows = {}
    with open(out / "timeseries.csv", newline="") as f:
        for row in csv.DictReader(f):
            tick = round(float(row["time"]) * PHYSICS_HZ)
            rows[(tick, int(row["vehicle"]))] = tuple(
                float(row[c]) for c in ("x", "y", "course", "turn_rate", "steer_cmd"))
    return rows


@pytest.mark.parametrize("case_name", sorted(CASES))
def test_closed_loop_equals_fmpy_master(case_name):
    assert HARNESS.exists(), f"{HARNESS} is missing: cargo build --release -p harness"
    assert FMU.exists(), f"{FMU} is missing: cargo run --release -p controller_fmu --bin pack"
    case = CASES[case_name]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scenario = tmp / f"{case_name}.toml"
        write_scenario(scenario, case_name, case)
        harness_rows = run_harness(scenario, tmp / "out")
    fmpy_rows = fly_with_fmpy(case)
    assert sorted(harness_rows) == sorted(fmpy_rows)
    assert len(fmpy_rows) == len(INITIAL) * (round(DURATION * LOG_HZ) + 1)
    worst = 0.0
    for key, ours in fmpy_rows.items():
        theirs = harness_rows[key]
        for a, b in zip(ours, theirs):
            worst = max(worst, abs(a - b))
    assert worst <= 1e-9, f"largest difference {worst}"
    # The loop did something: the vehicles turned (steering commands were not all zero).
    assert max(abs(v[4]) for v in fmpy_rows.values()) > 1e-3
