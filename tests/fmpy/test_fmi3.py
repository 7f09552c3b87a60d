"""FMI 3.0 against fmpy 0.3.32, byte for byte.

1. `harness simulate` of our own FMI 3.0 test FMUs (test_fmus/fmi3_models: Feedthrough3 with an
   input table of Float64, Int32 and Boolean columns, Dahlquist3, Stair3; default and other
   grids) writes the same CSV bytes as fmpy's `simulate_fmu` followed by `fmpy.util.write_csv`.
2. The same for five of the Modelica Reference FMUs built for FMI 3.0 from their C sources
   (test_fmus/reference_fmus/c, `pack_reference_fmus`): Feedthrough with an input table,
   VanDerPol, BouncingBall, Dahlquist and Stair, at their default experiments and others.
   Feedthrough's outputs of types the importer does not read (Float32, the 8-, 16- and 64-bit
   integers, Enumeration, Binary) are left out by naming the four it reads; asked for all,
   `harness simulate` refuses naming the first such variable.
3. The FMI 3.0 controller FMU (FormationController3.fmu): `fmpy validate` finds no problem,
   fmpy's `simulate_fmu` of it gives the same CSV bytes as of the FMI 2.0 FMU on the same
   input table and start values, and `harness simulate` of it the same bytes as fmpy.

The FMUs are packed by scripts/test.sh (`pack --fmi-version 3`, `pack_fmi3_test_fmus`,
`pack_reference_fmus`) into <target>/fmu/ (the Reference FMUs into <target>/fmu/reference/), where <target> is $CARGO_TARGET_DIR or <repo>/target; a missing FMU fails.
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmpy import simulate_fmu
from fmpy.util import write_csv
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]


def _target_dir() -> Path:
    value = os.environ.get("CARGO_TARGET_DIR")
    if not value:
        return REPO / "target"
    path = Path(value)
    return path if path.is_absolute() else REPO / path


TARGET = _target_dir()
HARNESS = TARGET / "release" / "harness"
FMU_DIR = TARGET / "fmu"


def _fmu(name: str) -> Path:
    path = FMU_DIR / name
    if not path.is_file():
        pytest.fail(f"{path} is missing: scripts/test.sh packs it "
                    "(pack --fmi-version 3, pack_fmi3_test_fmus, pack_reference_fmus)")
    return path


def _write_table(path: Path, names, rows) -> np.ndarray:
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in rows:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    return np.array([tuple(map(float, r)) for r in rows], dtype=[(n, np.float64) for n in names])


def _harness(fmu: Path, out: Path, input_file=None, start_values=None, outputs=None, **options):
    if not HARNESS.is_file():
        pytest.fail(f"{HARNESS} is missing: cargo build --release -p harness")
    args = [str(HARNESS), "simulate", str(fmu), "--output-file", str(out)]
    if input_file is not None:
        args += ["--input-file", str(input_file)]
    for name, value in (start_values or {}).items():
        args += ["--start-value", f"{name}={value}"]
    for name in outputs or []:
        args += ["--output-variable", name]
    for key, value in options.items():
        args += ["--" + key.replace("_", "-"), repr(value)]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return out.read_bytes()


def _fmpy(fmu: Path, out: Path, signals=None, start_values=None, outputs=None, **options):
    result = simulate_fmu(str(fmu), input=signals, start_values=start_values or {},
                          output=outputs, **options)
    write_csv(str(out), result)
    return out.read_bytes()


FEEDTHROUGH_NAMES = ["time", "Float64_continuous_input", "Float64_discrete_input",
                     "Int32_input", "Boolean_input"]
# Repeated times (events), irregular rows, values between the grid points.
FEEDTHROUGH_ROWS = [(0.0, 0.0, 0.0, 0, 0), (0.35, 1.5, 0.0, 3, 0), (0.35, 2.5, 1.0, 3, 1),
                    (1.0, -1.0, 1.0, -7, 1), (1.23, 3.0, 2.0, 5, 0), (2.0, 0.125, 3.0, 9, 1)]

CASES = [
    ("Feedthrough3.fmu", True, {}, {}),
    ("Feedthrough3.fmu", True, {"Float64_tunable_parameter": 0.5},
     {"stop_time": 1.7, "output_interval": 0.05}),
    ("Dahlquist3.fmu", False, {}, {}),
    ("Dahlquist3.fmu", False, {"k": 2.5}, {"stop_time": 3.0, "output_interval": 0.25}),
    ("Stair3.fmu", False, {}, {}),
    ("Stair3.fmu", False, {}, {"stop_time": 12.0, "output_interval": 0.3}),
]


@pytest.mark.parametrize("name,with_input,start_values,options", CASES)
def test_harness_simulate_equals_fmpy_bytes(tmp_path, name, with_input, start_values, options):
    fmu = _fmu(name)
    signals = input_file = None
    if with_input:
        input_file = tmp_path / "input.csv"
        signals = _write_table(input_file, FEEDTHROUGH_NAMES, FEEDTHROUGH_ROWS)
    ours = _harness(fmu, tmp_path / "harness.csv", input_file, start_values, **options)
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", signals, start_values, **options)
    assert len(theirs.splitlines()) > 10
    assert ours == theirs


REFERENCE_FEEDTHROUGH_OUTPUTS = ["Float64_continuous_output", "Float64_discrete_output",
                                 "Int32_output", "Boolean_output"]

# name, with the input table, start values, options
REFERENCE_CASES = [
    ("Feedthrough", True, {}, {}),
    ("Feedthrough", True, {"Float64_tunable_parameter": 0.5, "Float64_fixed_parameter": 2.0},
     {"stop_time": 1.7, "output_interval": 0.05}),
    ("VanDerPol", False, {}, {}),
    ("VanDerPol", False, {"mu": 1.5}, {"stop_time": 5.0, "output_interval": 0.05}),
    ("BouncingBall", False, {}, {}),
    ("BouncingBall", False, {"e": 0.5}, {"stop_time": 7.3}),
    ("Dahlquist", False, {}, {}),
    ("Dahlquist", False, {"k": 2.5}, {"stop_time": 3.0, "output_interval": 0.25}),
    ("Stair", False, {}, {}),
    ("Stair", False, {}, {"stop_time": 12.0, "output_interval": 0.3}),
]


@pytest.mark.parametrize("name,with_input,start_values,options", REFERENCE_CASES)
def test_harness_simulates_the_reference_fmus_as_fmpy(tmp_path, name, with_input, start_values,
                                                       options):
    fmu = _fmu(f"reference/{name}.fmu")
    signals = input_file = outputs = None
    if with_input:
        input_file = tmp_path / "input.csv"
        signals = _write_table(input_file, FEEDTHROUGH_NAMES, FEEDTHROUGH_ROWS)
        outputs = REFERENCE_FEEDTHROUGH_OUTPUTS
    ours = _harness(fmu, tmp_path / "harness.csv", input_file, start_values, outputs, **options)
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", signals, start_values, outputs, **options)
    assert len(theirs.splitlines()) > 10
    assert ours == theirs


def test_types_the_importer_does_not_read_are_named():
    fmu = _fmu("reference/Feedthrough.fmu")
    done = subprocess.run([str(HARNESS), "simulate", str(fmu), "--output-file", os.devnull],
                          capture_output=True, text=True)
    assert done.returncode == 1, done.stderr
    assert '"Float32_continuous_output" (line 43) is a Float32' in done.stderr, done.stderr


def _controller_table(path: Path):
    names = ["time", "x", "y", "course", "speed", "turn_rate", "nbr[1].x", "nbr[1].y",
             "nbr[1].valid", "nbr[2].x", "nbr[2].y", "nbr[2].valid"]
    rows = []
    for i in range(41):
        t = 0.25 * i
        rows.append((t, 0.5 * t, 0.1 * t, 0.05 * t, 1.0, 0.01, 3 + 0.4 * t, 2 - 0.1 * t,
                     1.0 if t < 6 else 0.0, -2 + 0.45 * t, 1.0, 1.0))
    return _write_table(path, names, rows)


def test_the_fmi3_controller_validates():
    assert validate_fmu(str(_fmu("FormationController3.fmu"))) == []


def test_the_fmi3_controller_gives_the_fmi2_outputs_bit_for_bit(tmp_path):
    signals = _controller_table(tmp_path / "input.csv")
    start = {"K": -1.5, "observer_integrator": 2, "gain_schedule": True}
    two = _fmpy(_fmu("FormationController.fmu"), tmp_path / "fmi2.csv", signals, start,
                stop_time=10.0)
    three = _fmpy(_fmu("FormationController3.fmu"), tmp_path / "fmi3.csv", signals, start,
                  stop_time=10.0)
    assert len(two.splitlines()) == 202
    assert two == three


def test_harness_simulates_the_fmi3_controller_as_fmpy(tmp_path):
    fmu = _fmu("FormationController3.fmu")
    signals = _controller_table(tmp_path / "input.csv")
    start = {"K": -1.5, "observer_kind": 3}
    ours = _harness(fmu, tmp_path / "harness.csv", tmp_path / "input.csv", start,
                    stop_time=10.0)
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", signals, start, stop_time=10.0)
    assert ours == theirs
