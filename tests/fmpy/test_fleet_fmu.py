"""The fleet FMU (SubmarineFleet.fmu) in fmpy 0.3.32: validation, a simulation with an input
table of constant commands checked against hand formulas of (4.1), FMU states, and the
refusal of a step that is not a whole number of physics steps."""

import math
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT, run_cargo_bin

# models/albacore.toml
RHO = 998.0
S1, S3 = 0.0214, 0.128
CD1, CD3 = 0.2, 1.0
T_MAX = 35.0
MASS, VOLUME, G = 7.79, 7.845e-3, 9.81


def newest_source() -> float:
    roots = [REPO_ROOT / "plant_fmu" / "src", REPO_ROOT / "plant" / "src", REPO_ROOT / "fmi_export" / "src"]
    return max(p.stat().st_mtime for root in roots for p in root.rglob("*.rs"))


@pytest.fixture(scope="session")
def fleet_fmu(fmu_dir):
    """The default SubmarineFleet.fmu (up to 16 boats), packed only when missing or stale."""
    path = fmu_dir / "SubmarineFleet.fmu"
    if not path.is_file() or path.stat().st_mtime < newest_source():
        run_cargo_bin("plant_fmu", "pack_fleet")
    assert path.is_file(), f"pack did not write {path}"
    return path


def test_fmpy_validate_finds_no_problems(fleet_fmu):
    assert validate_fmu(str(fleet_fmu)) == []
    cli = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fleet_fmu)], capture_output=True, text=True)
    assert cli.returncode == 0 and "No problems found" in cli.stdout, cli.stdout + cli.stderr


def test_the_variables_a_controller_connects_to(fleet_fmu):
    md = read_model_description(str(fleet_fmu))
    by_name = {v.name: v for v in md.modelVariables}
    for k in (1, 16):
        for name in ["x", "y", "course", "speed", "turn_rate", "depth"]:
            assert by_name[f"veh[{k}].{name}"].causality == "output"
            assert by_name[f"veh[{k}].{name}"].type == "Real"
        assert by_name[f"veh[{k}].valid"].type == "Boolean"
        for name in ["turn_rate_cmd", "elevator_cmd", "thrust_cmd"]:
            assert by_name[f"veh[{k}].{name}"].causality == "input"
    assert "veh[17].x" not in by_name
    assert by_name["vehicles"].start == "16"
    assert float(by_name["vehicle.table_4_1.mass"].start) == MASS
    assert float(by_name["vehicle.hydrodynamics.drag_coefficients[1]"].start) == CD1


def test_constant_commands_reach_the_hand_steady_states(fleet_fmu):
    """Boat 1 at thrust 0.1 settles at sqrt(2 u_t T_max / (rho S1 Cd1)) (4.1); boat 2 at
    thrust 0 rises at the terminal speed of its net lift, sqrt(2 (rho V - m) g / (rho S3 Cd3))."""
    stop = 60.0
    times = np.array([0.0, stop])
    inputs = np.array(
        [(t, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0) for t in times],
        dtype=[
            ("time", np.float64),
            ("veh[1].turn_rate_cmd", np.float64),
            ("veh[1].elevator_cmd", np.float64),
            ("veh[1].thrust_cmd", np.float64),
            ("veh[2].turn_rate_cmd", np.float64),
            ("veh[2].elevator_cmd", np.float64),
            ("veh[2].thrust_cmd", np.float64),
        ],
    )
    result = simulate_fmu(
        str(fleet_fmu),
        start_values={"vehicles": 2, "veh[1].depth0": 5.0, "veh[2].depth0": 5.0, "veh[2].y0": 10.0},
        input=inputs,
        stop_time=stop,
        step_size=0.05,
        output_interval=0.5,
        output=["veh[1].true_u", "veh[1].true_pitch", "veh[1].speed", "veh[2].true_w", "veh[2].true_speed", "veh[2].depth", "veh[3].x"],
    )
    last = result[-1]
    steady = math.sqrt(2.0 * 0.1 * T_MAX / (RHO * S1 * CD1))
    assert last["veh[1].true_u"] == pytest.approx(steady, rel=0.005)
    assert last["veh[1].speed"] == pytest.approx(steady, rel=0.005)
    assert abs(last["veh[1].true_pitch"]) < 1e-6
    rise = math.sqrt(2.0 * (RHO * VOLUME - MASS) * G / (RHO * S3 * CD3))
    assert -last["veh[2].true_w"] == pytest.approx(rise, rel=0.005)
    assert last["veh[2].true_speed"] < 1e-9
    assert last["veh[2].depth"] < 5.0 - 0.9 * rise * 50.0
    # A boat beyond `vehicles` reads 0.
    assert last["veh[3].x"] == 0.0


class Fleet:
    """One FMU2Slave of the fleet with two boats."""

    def __init__(self, fmu_path, unzipdir, name):
        md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.slave.instantiate()

    def initialize(self):
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.setInteger([self.vr["vehicles"]], [2])
        self.slave.exitInitializationMode()

    def step(self, n, h=0.05):
        t = n * h
        self.slave.setReal(
            [self.vr["veh[1].turn_rate_cmd"], self.vr["veh[1].thrust_cmd"], self.vr["veh[2].turn_rate_cmd"], self.vr["veh[2].elevator_cmd"]],
            [0.3 * math.sin(0.2 * t), 0.2, -0.2, 0.1 * math.cos(t)],
        )
        self.slave.doStep(t, h)
        names = [f"veh[{k}].{f}" for k in (1, 2) for f in ("x", "y", "course", "depth", "true_r", "rudder")]
        return self.slave.getReal([self.vr[n] for n in names])

    def free(self):
        self.slave.terminate()
        self.slave.freeInstance()


def test_fmu_state_save_restore_reproduces_the_future(fleet_fmu):
    unzipdir = extract(str(fleet_fmu))
    f = Fleet(fleet_fmu, unzipdir, "f")
    f.initialize()
    for n in range(40):
        f.step(n)
    state = f.slave.getFMUstate()
    serialized = f.slave.serializeFMUstate(state)
    future = [f.step(n) for n in range(40, 100)]
    f.slave.setFMUstate(state)
    assert f.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(40 * 0.05, abs=1e-12)
    assert [f.step(n) for n in range(40, 100)] == future
    f.slave.freeFMUstate(state)

    other = Fleet(fleet_fmu, unzipdir, "other")
    restored = other.slave.deSerializeFMUstate(serialized)
    other.slave.setFMUstate(restored)
    assert [other.step(n) for n in range(40, 100)] == future
    other.slave.freeFMUstate(restored)
    f.free()
    other.free()


def test_a_step_of_a_fraction_of_a_physics_step_is_refused(fleet_fmu):
    unzipdir = extract(str(fleet_fmu))
    messages = []
    md = read_model_description(str(fleet_fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="SubmarineFleet", instanceName="f")

    def logger(env, instance, status, category, message):
        messages.append(message.decode())

    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
    from fmpy import calloc, free
    from fmpy.logging import addLoggerProxy
    from ctypes import byref

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    slave.instantiate(callbacks=callbacks)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    with pytest.raises(FMICallException):
        slave.doStep(0.0, 0.0123)
    assert any("not a whole number of physics steps" in m for m in messages), messages
    slave.doStep(0.0, 0.05)
    slave.terminate()
    slave.freeInstance()
