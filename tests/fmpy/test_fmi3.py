"""FMI 3.0 against fmpy 0.3.32, byte for byte.

1. `harness simulate` writes the same CSV bytes as fmpy's `simulate_fmu` followed by
   `fmpy.util.write_csv` for five of the Modelica Reference FMUs built for FMI 3.0 from their C sources
   (test_fmus/reference_fmus/c, `pack_reference_fmus`): Feedthrough with an input table,
   VanDerPol, BouncingBall, Dahlquist and Stair, at their default experiments and others.
   Feedthrough is simulated with all its outputs (Float32, Float64, every integer type,
   Boolean, Enumeration; its String and Binary outputs are left out, as fmpy leaves them out)
   and an input table with a column for every input fmpy sets from a table; a Binary input
   column, which fmpy cannot set (no setter), is refused naming the variable.
2. The FMI 3.0 controller FMU (FormationController3.fmu): `fmpy validate` finds no problem,
   fmpy's `simulate_fmu` of it gives the same CSV bytes as of the FMI 2.0 FMU on the same
   input table and start values, and `harness simulate` of it the same bytes as fmpy.

The FMUs are packed by scripts/test.sh (`pack --fmi-version 3`, `pack_reference_fmus`) into <target>/fmu/ (the Reference FMUs into <target>/fmu/reference/), where <target> is $CARGO_TARGET_DIR or <repo>/target; a missing FMU fails.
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
                    "(pack --fmi-version 3, pack_reference_fmus)")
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


# Every input type of the Reference Feedthrough. Fractional integers are truncated toward
# zero (numpy's cast), Float32 values rounded to float (and the continuous one interpolated
# in double, then rounded); the values include float32 texts in both of numpy's notations.
REFERENCE_FEEDTHROUGH_NAMES = [
    "time", "Float32_continuous_input", "Float32_discrete_input", "Float64_continuous_input",
    "Float64_discrete_input", "Int8_input", "UInt8_input", "Int16_input", "UInt16_input",
    "Int32_input", "UInt32_input", "Int64_input", "UInt64_input", "Boolean_input",
    "Enumeration_input"]
REFERENCE_FEEDTHROUGH_ROWS = [
    (0.0, 0.0, 0.1, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1),
    (0.2, 1e-5, 123456.7, 1.5, 0.0, -128, 255, -32768, 65535, 3, 4294967295, -2**53, 2**53,
     0, 1),
    (0.55, 2.5e-3, 1e-4, 2.0, 0.5, 1, 2, 3, 4, 5, 6, 7, 8, 1, 2),
    (0.55, 2.5e7, -2.5e-6, 2.5, 1.0, 127.9, 200.9, 32767.5, 1.5, 3, 7.7, 2**53, 12.9, 1, 2),
    (1.0, -1.0, 1e6, -1.0, 1.0, -5.5, 0, -7.2, 17, -7, 3, -9.99, 0.5, 1, 2),
    (1.23, 3.0e-9, 0.3, 3.0, 2.0, 5, 1, 5, 2, 5, 5, 5, 5, 0, 1),
    (2.0, 0.125, 3.4e38, 0.125, 3.0, 9, 2, 9, 3, 9, 9, 9, 9, 1, 2),
]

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
    signals = input_file = None
    if with_input:
        input_file = tmp_path / "input.csv"
        signals = _write_table(input_file, REFERENCE_FEEDTHROUGH_NAMES,
                               REFERENCE_FEEDTHROUGH_ROWS)
    ours = _harness(fmu, tmp_path / "harness.csv", input_file, start_values, **options)
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", signals, start_values, **options)
    assert len(theirs.splitlines()) > 10
    if name == "Feedthrough":
        header = theirs.splitlines()[0].decode()
        # Every output but the String and Binary ones, grouped by type as fmpy's Recorder.
        assert header == ('"time","Float32_continuous_output","Float32_discrete_output",'
                          '"Float64_continuous_output","Float64_discrete_output","Int8_output",'
                          '"UInt8_output","Int16_output","UInt16_output","Int32_output",'
                          '"UInt32_output","Int64_output","Enumeration_output","UInt64_output",'
                          '"Boolean_output"'), header
    assert ours == theirs


# Start values of every Feedthrough parameter and input type (fmpy's `int()`/`float()` of the
# text, then the C type), simulated with all outputs and no input table.
FEEDTHROUGH_START_VALUES = {
    "Float32_continuous_input": "0.1", "Float32_discrete_input": "-3.4e+38",
    "Float64_fixed_parameter": "2.0", "Int8_input": "-100", "UInt8_input": "250",
    "Int16_input": "-30000", "UInt16_input": "60000", "UInt32_input": "4000000000",
    "Int64_input": "-9007199254740993", "UInt64_input": "18446744073709551615",
    "Enumeration_input": "2", "Boolean_input": "true",
}


def test_start_values_of_every_type_are_set_as_fmpy_sets_them(tmp_path):
    fmu = _fmu("reference/Feedthrough.fmu")
    ours = _harness(fmu, tmp_path / "harness.csv", None, FEEDTHROUGH_START_VALUES)
    converted = {}
    md = {v.name: v for v in __import__("fmpy").read_model_description(str(fmu)).modelVariables}
    for name, text in FEEDTHROUGH_START_VALUES.items():
        converted[name] = text if md[name].type == "Boolean" else md[name]._python_type(
            float(text) if md[name].type.startswith("Float") else int(text))
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", None, converted)
    assert b"18446744073709551615" in theirs and b"-9007199254740993" in theirs
    assert ours == theirs


def test_a_binary_input_column_is_refused_as_fmpy_cannot_set_it(tmp_path):
    fmu = _fmu("reference/Feedthrough.fmu")
    input_file = tmp_path / "input.csv"
    signals = _write_table(input_file, ["time", "Binary_input"], [(0.0, 1.0), (1.0, 2.0)])
    with pytest.raises(KeyError):
        simulate_fmu(str(fmu), input=signals)
    done = subprocess.run([str(HARNESS), "simulate", str(fmu), "--input-file", str(input_file),
                           "--output-file", os.devnull], capture_output=True, text=True)
    assert done.returncode == 1, done.stderr
    assert '"Binary_input"' in done.stderr and "Binary" in done.stderr, done.stderr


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


def test_harness_info_lists_every_feedthrough_variable_with_fmpys_type():
    from fmpy import read_model_description
    fmu = _fmu("reference/Feedthrough.fmu")
    done = subprocess.run([str(HARNESS), "info", str(fmu)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split("\nVariables (")[1].splitlines()[2:]
    rows = [line.split()[:5] for line in lines]
    expected = [[v.name, str(v.valueReference), v.type, v.causality, v.variability]
                for v in read_model_description(str(fmu)).modelVariables]
    assert len(expected) == 35
    assert rows == expected


def test_float32_values_of_every_magnitude_print_as_numpy_prints_them(tmp_path):
    # Held Float32 values from 1e-45 to 3e38 and both signs (fmpy rounds the table to float32
    # and prints each with numpy's float32 `str`), one per output row.
    rng = np.random.default_rng(5)
    values = np.concatenate([
        rng.choice([-1.0, 1.0], 600) * 10.0 ** rng.uniform(-45, 38.5, 600),
        np.float32(rng.uniform(-2e6, 2e6, 100)).astype(np.float64),
        [1e-4, 9.9999997e-05, 1e6, 999999.94, 0.0, -0.0, 16777217.0, 1e-45, 3.4028235e38]])
    rows = [(0.01 * i, v) for i, v in enumerate(values)]
    input_file = tmp_path / "input.csv"
    signals = _write_table(input_file, ["time", "Float32_discrete_input"], rows)
    options = {"stop_time": 0.01 * (len(rows) - 1), "output_interval": 0.01}
    outputs = ["Float32_discrete_output"]
    fmu = _fmu("reference/Feedthrough.fmu")
    ours = _harness(fmu, tmp_path / "harness.csv", input_file, None, outputs, **options)
    theirs = _fmpy(fmu, tmp_path / "fmpy.csv", signals, None, outputs, **options)
    assert len(theirs.splitlines()) > 700
    assert b"e+" in theirs and b"e-" in theirs
    assert ours == theirs
