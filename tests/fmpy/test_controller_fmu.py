"""The formation controller FMU in fmpy 0.3.32: validation, simulate_fmu against the pure
Rust controller (harness's control_replay, which drives the control crate with fmpy's grid,
interpolation and CSV reading from fmi_import::simulate), independent instances in one process, FMU states, misuse, and a 32-vehicle
pack."""

import csv
import math
import subprocess
import sys
from ctypes import byref

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
    fmi2Terminated,
)
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

H = 0.05
STOP = 8.0
M = 15
SCALAR_OUTPUTS = ["turn_rate_cmd", "steer_cmd", "elevator_cmd", "thrust_cmd", "order_estimate", "K_effective"]
NEIGHBOUR_OUTPUTS = ["rel_course", "est_x", "est_y", "est_s", "est_v"]


def output_names(m=M):
    names = list(SCALAR_OUTPUTS)
    for j in range(1, m + 1):
        names += [f"nbr[{j}].{f}" for f in NEIGHBOUR_OUTPUTS]
    return names


def input_names(m=M):
    names = ["x", "y", "course", "speed", "turn_rate", "depth"]
    for j in range(1, m + 1):
        names += [f"nbr[{j}].x", f"nbr[{j}].y", f"nbr[{j}].course", f"nbr[{j}].valid"]
    return names


def scene(t):
    """Own vehicle on a circle with varying speed and depth; neighbour 1 straight and always
    tracked; neighbour 2 circling and lost for 3.95 <= t < 5.25; the others absent."""
    row = {
        "x": 2.5 * math.sin(0.25 * t),
        "y": 2.5 * (1.0 - math.cos(0.25 * t)),
        "course": 0.25 * t,
        "speed": 0.625 + 0.05 * math.sin(t),
        "turn_rate": 0.25,
        "depth": 1.5 + 0.2 * math.sin(0.5 * t),
        "nbr[1].x": 4.0 + 0.9 * t * math.cos(0.4),
        "nbr[1].y": -2.0 + 0.9 * t * math.sin(0.4),
        "nbr[1].course": 0.4,
        "nbr[1].valid": True,
        "nbr[2].x": -3.0 + 2.0 * math.cos(0.3 * t),
        "nbr[2].y": 1.0 + 2.0 * math.sin(0.3 * t),
        "nbr[2].course": 0.3 * t + math.pi / 2,
        "nbr[2].valid": not (3.95 <= t < 5.25),
    }
    for j in range(3, M + 1):
        row.update({f"nbr[{j}].x": 0.0, f"nbr[{j}].y": 0.0, f"nbr[{j}].course": 0.0, f"nbr[{j}].valid": False})
    return row


def input_table(times, gain_column=False):
    """A structured array for simulate_fmu (and the same rows for control_replay). Off-grid
    sample times exercise fmpy's interpolation; the validity switch of neighbour 2 and the
    optional step of the tunable K are input events fmpy steps to."""
    names = input_names()
    if gain_column:
        names.append("K")
    dtype = [("time", np.float64)] + [(n, np.bool_ if n.endswith(".valid") else np.float64) for n in names]
    rows = []
    for t in times:
        row = scene(t)
        if gain_column:
            row["K"] = -1.0 if t < 5.98 else -2.0
        rows.append((t, *[row[n] for n in names]))
    return np.array(rows, dtype=dtype)


def write_csv(path, signals):
    names = signals.dtype.names
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in signals:
            cells = []
            for name, value in zip(names, row):
                cells.append(("1" if value else "0") if signals.dtype[name] == np.bool_ else repr(float(value)))
            f.write(",".join(cells) + "\n")


def read_csv(path):
    with open(path) as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) for x in r] for r in reader]
    data = np.array(rows)
    return {name: data[:, i] for i, name in enumerate(header)}


def replay(cargo_bin, tmp_path, signals, params, stop=STOP, interval=H):
    inp, out = tmp_path / "replay_in.csv", tmp_path / "replay_out.csv"
    write_csv(inp, signals)
    args = ["--input", str(inp), "--output", str(out), "--stop", repr(stop), "--interval", repr(interval)]
    for name, value in params.items():
        args += ["--param", f"{name}={int(value) if isinstance(value, bool) else value}"]
    cargo_bin("harness", "control_replay", *args)
    return read_csv(out)


CASES = {
    "parallel_measured": ({}, False),
    "parallel_observer_euler": ({"use_observer": True, "observer_integrator": 1}, False),
    "parallel_observer_exact_K_steps": ({"use_observer": True, "observer_integrator": 2}, True),
    "parallel_schedule_own_turn_observer": (
        {"use_observer": True, "observer_integrator": 2, "observer_kind": 2, "gain_schedule": True},
        False,
    ),
    "circular_measured": ({"formation": 2, "K": 1.0}, False),
    "circular_observer_euler": ({"formation": 2, "K": 1.0, "use_observer": True, "observer_integrator": 1}, False),
    "circular_observer_exact": ({"formation": 2, "K": 1.0, "use_observer": True, "observer_integrator": 2}, False),
    "circular_kalman_observer": (
        {"formation": 2, "K": 1.0, "use_observer": True, "observer_kind": 3,
         "ekf_position_noise": 0.02, "ekf_accel_noise": 0.1},
        False,
    ),
}


def test_fmpy_validate_finds_no_problems(controller_fmu):
    assert validate_fmu(str(controller_fmu)) == []
    cli = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(controller_fmu)], capture_output=True, text=True)
    assert "No problems found." in cli.stdout, cli.stdout + cli.stderr


def test_model_description_as_fmpy_reads_it(controller_fmu):
    md = read_model_description(str(controller_fmu))
    assert md.coSimulation.modelIdentifier == "FormationController"
    assert md.variableNamingConvention == "structured"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.canBeInstantiatedOnlyOncePerProcess
    names = [v.name for v in md.modelVariables]
    assert set(output_names()) == {v.name for v in md.modelVariables if v.causality == "output"}
    assert set(input_names()) == {v.name for v in md.modelVariables if v.causality == "input"}
    vrs = [v.valueReference for v in md.modelVariables]
    assert len(set(vrs)) == len(vrs), "value references must be unique (fmpy does not check)"
    assert "nbr[15].est_v" in names and "nbr[16].x" not in names
    assert float(md.defaultExperiment.stepSize) == 0.05


@pytest.mark.parametrize("case", list(CASES))
def test_simulate_fmu_equals_the_rust_controller(controller_fmu, cargo_bin, tmp_path, case):
    params, gain_column = CASES[case]
    times = [round(0.13 * k, 12) for k in range(66)]  # off the 0.05 s grid, past STOP
    signals = input_table(times, gain_column)
    result = simulate_fmu(
        str(controller_fmu),
        start_time=0.0,
        stop_time=STOP,
        output_interval=H,
        input=signals,
        start_values=params,
        output=output_names(),
    )
    expected = replay(cargo_bin, tmp_path, signals, params)
    assert len(result) == len(expected["time"]), "same communication points (events included)"
    # The validity switches at the table times 4.03 and 5.33 and the K step at 5.98 are off
    # the 0.05 s grid: fmpy steps to each of them in addition to the regular points.
    events = 3 if gain_column else 2
    assert len(result) == round(STOP / H) + 1 + events
    np.testing.assert_allclose(result["time"], expected["time"], rtol=0, atol=1e-12)
    for name in output_names():
        np.testing.assert_allclose(result[name], expected[name], rtol=0, atol=1e-12, err_msg=name)
    # The comparison means something: commands move, neighbour 1 is seen, absent ones are 0.
    assert np.ptp(result["turn_rate_cmd"]) > 1e-3
    assert np.max(np.abs(result["nbr[1].rel_course"])) > 1e-3
    assert np.all(result["nbr[3].est_x"] == 0.0)
    if params.get("use_observer"):
        assert np.max(np.abs(result["nbr[1].est_s"])) > 1e-3
    assert result["thrust_cmd"][0] == 0.1, "before the first step thrust_cmd reads thrust"


def capturing_callbacks(messages):
    def logger(env, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


class Slave:
    """An FMU2Slave with its value references by name and a captured log."""

    def __init__(self, fmu_path, unzipdir, name, params=None):
        self.md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=capturing_callbacks(self.messages))
        self.params = params or {}

    def initialize(self):
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for name, value in self.params.items():
            if isinstance(value, bool):
                self.slave.setBoolean([self.vr[name]], [value])
            elif isinstance(value, int):
                self.slave.setInteger([self.vr[name]], [value])
            else:
                self.slave.setReal([self.vr[name]], [value])
        self.slave.exitInitializationMode()

    def set_inputs(self, row):
        reals = [n for n in input_names() if not n.endswith(".valid")]
        bools = [n for n in input_names() if n.endswith(".valid")]
        self.slave.setReal([self.vr[n] for n in reals], [row[n] for n in reals])
        self.slave.setBoolean([self.vr[n] for n in bools], [row[n] for n in bools])

    def outputs(self):
        return self.slave.getReal([self.vr[n] for n in output_names()])

    def step(self, n, row):
        self.set_inputs(row)
        self.slave.doStep(currentCommunicationPoint=n * H, communicationStepSize=H)
        return self.outputs()

    def last_error(self):
        return [m for s, c, m in self.messages if s == 3]

    def free(self):
        self.slave.freeInstance()


def shifted_scene(t):
    row = scene(t)
    row["x"] += 1.5
    row["course"] -= 0.7
    row["nbr[1].course"] = 1.1
    return row


def test_second_instance_in_the_same_process_is_independent(controller_fmu, cargo_bin, tmp_path):
    unzipdir = extract(str(controller_fmu))
    params_a = {"use_observer": True}
    params_b = {"formation": 2, "K": 1.0, "use_observer": True, "observer_integrator": 1}
    a = Slave(controller_fmu, unzipdir, "a", params_a)
    b = Slave(controller_fmu, unzipdir, "b", params_b)
    a.initialize()
    b.initialize()
    n_steps = 60
    got_a, got_b = [], []
    for n in range(n_steps):
        got_a.append(a.step(n, scene(n * H)))
        got_b.append(b.step(n, shifted_scene(n * H)))
    # Each against the Rust controller alone, driven with the same samples (a table on the
    # 0.05 s grid: fmpy-style interpolation at the table's own times gives the samples).
    for params, scene_of, got in [(params_a, scene, got_a), (params_b, shifted_scene, got_b)]:
        names = input_names()
        dtype = [("time", np.float64)] + [(n, np.bool_ if n.endswith(".valid") else np.float64) for n in names]
        table = np.array([(n * H, *[scene_of(n * H)[k] for k in names]) for n in range(n_steps + 1)], dtype=dtype)
        expected = replay(cargo_bin, tmp_path, table, params, stop=n_steps * H)
        for i, name in enumerate(output_names()):
            column = np.array([row[i] for row in got])
            np.testing.assert_allclose(column, expected[name][1:], rtol=0, atol=1e-12, err_msg=name)
    assert got_a != got_b
    a.free()
    b.free()


def test_fmu_state_save_restore_reproduces_the_future(controller_fmu):
    unzipdir = extract(str(controller_fmu))
    s = Slave(controller_fmu, unzipdir, "s", {"use_observer": True, "formation": 2, "K": 1.0})
    s.initialize()
    for n in range(20):
        s.step(n, scene(n * H))
    state = s.slave.getFMUstate()
    serialized = s.slave.serializeFMUstate(state)
    future = [s.step(n, scene(n * H)) for n in range(20, 50)]
    assert s.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(50 * H, abs=1e-12)
    s.slave.setFMUstate(state)
    assert s.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(20 * H, abs=1e-12)
    assert [s.step(n, scene(n * H)) for n in range(20, 50)] == future
    s.slave.freeFMUstate(state)

    # The serialized state restores in a second instance.
    other = Slave(controller_fmu, unzipdir, "other")
    restored = other.slave.deSerializeFMUstate(serialized)
    other.slave.setFMUstate(restored)
    assert [other.step(n, scene(n * H)) for n in range(20, 50)] == future
    other.slave.freeFMUstate(restored)
    with pytest.raises(FMICallException) as e:
        other.slave.deSerializeFMUstate(b"\x00" * 64)
    assert e.value.status == 3
    assert any("serialized state refused" in m for m in other.last_error())
    s.free()
    other.free()


def test_misuse_returns_errors_and_never_crashes(controller_fmu):
    unzipdir = extract(str(controller_fmu))
    s = Slave(controller_fmu, unzipdir, "misuse")
    vr = s.vr

    def refused(call, *fragments):
        s.messages.clear()
        with pytest.raises(FMICallException) as e:
            call()
        assert e.value.status == 3, "fmi2Error, never fmi2Discard"
        errors = s.last_error()
        assert any(all(f in m for f in fragments) for m in errors), errors

    refused(lambda: s.slave.doStep(0.0, H), "fmi2DoStep: illegal call sequence")
    refused(lambda: s.slave.exitInitializationMode(), "fmi2ExitInitializationMode: illegal call sequence")
    refused(lambda: s.slave.setReal([9999], [1.0]), "unknown value reference 9999")
    refused(lambda: s.slave.setReal([vr["x"]], [float("nan")]), "x = NaN")
    refused(lambda: s.slave.setReal([vr["nbr[4].y"]], [float("inf")]), "nbr[4].y = inf")
    refused(lambda: s.slave.setReal([vr["thrust"]], [5.0]), "parameter thrust refused")
    refused(lambda: s.slave.setInteger([vr["formation"]], [7]), "formation = 7")
    refused(lambda: s.slave.setReal([vr["formation"]], [1.0]), "formation", "Integer variable")
    s.initialize()
    refused(lambda: s.slave.getReal([vr["use_observer"]]), "use_observer", "Boolean variable")
    refused(lambda: s.slave.setBoolean([vr["use_observer"]], [True]), "use_observer is a fixed parameter")
    refused(lambda: s.slave.setReal([vr["turn_rate_cmd"]], [0.0]), "turn_rate_cmd is an output")
    refused(lambda: s.slave.doStep(1.0, H), "currentCommunicationPoint = 1")
    refused(lambda: s.slave.doStep(0.0, -H), "communicationStepSize = -0.05")
    refused(lambda: s.slave.cancelStep(), "fmi2CancelStep")
    refused(lambda: s.slave.getRealOutputDerivatives([vr["turn_rate_cmd"]], [1]), "fmi2GetRealOutputDerivatives")
    # After all that the instance runs normally.
    outputs = [s.step(n, scene(n * H)) for n in range(10)]
    assert all(math.isfinite(x) for row in outputs for x in row)
    assert s.slave.getBooleanStatus(fmi2Terminated) == 0
    assert s.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(10 * H, abs=1e-12)
    s.slave.terminate()
    refused(lambda: s.slave.doStep(10 * H, H), "fmi2DoStep: illegal call sequence", "terminated")
    s.slave.reset()
    s.initialize()
    assert s.step(0, scene(0.0)) == outputs[0], "reset reproduces a fresh run"
    s.free()


def test_pack_with_32_vehicles_gives_31_neighbours(controller_fmu, controller_fmu_32):
    assert validate_fmu(str(controller_fmu_32)) == []
    md = read_model_description(str(controller_fmu_32))
    names = {v.name for v in md.modelVariables}
    assert "nbr[31].x" in names and "nbr[31].est_v" in names and "nbr[32].x" not in names
    assert len(md.modelVariables) == 20 + 6 + 6 + 9 * 31
    assert md.guid != read_model_description(str(controller_fmu)).guid
    # It instantiates (the size reaches the binary through resources/config.txt) and runs
    # with the last neighbour slot in use: the measured relative course of nbr[31].
    dtype = [("time", np.float64), ("nbr[31].x", np.float64), ("nbr[31].y", np.float64),
             ("nbr[31].course", np.float64), ("nbr[31].valid", np.bool_)]
    signals = np.array([(0.0, 3.0, 1.0, 0.5, True), (1.0, 3.5, 1.2, 0.5, True)], dtype=dtype)
    result = simulate_fmu(str(controller_fmu_32), stop_time=1.0, output_interval=H, input=signals,
                          output=["turn_rate_cmd", "nbr[31].rel_course", "nbr[30].rel_course"])
    assert len(result) == 21
    assert np.all(result["nbr[31].rel_course"][1:] == pytest.approx(0.5, abs=1e-12))
    assert np.all(result["nbr[30].rel_course"] == 0.0)
