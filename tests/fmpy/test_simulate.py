"""`harness simulate` against fmpy's own `simulate_fmu` (fmpy 0.3.32), to 1e-12.

Cases: the Feedthrough test FMU (target/fmu/Feedthrough.fmu) with an input table of
continuous, discrete, Integer, Boolean and tunable columns (repeated times, irregular
rows), with the DefaultExperiment and with other grids, start values and output
variables; and the formation controller FMU (target/fmu/FormationController.fmu) with the
input table of a scripted neighbour. The controller FMU is packed on another branch: while
it is missing the case is skipped, except under CI=true, where a missing FMU fails.

The harness binary is <target>/release/harness, where <target> is $CARGO_TARGET_DIR or
<repo>/target (scripts/test.sh builds it and packs the FMUs before pytest).
"""

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv

REPO = Path(__file__).resolve().parents[2]
TOLERANCE = 1e-12


def _target_dir() -> Path:
    value = os.environ.get("CARGO_TARGET_DIR")
    if not value:
        return REPO / "target"
    path = Path(value)
    # cargo reads a relative CARGO_TARGET_DIR from the current directory
    return path if path.is_absolute() else Path.cwd() / path


TARGET = _target_dir()
HARNESS = TARGET / "release" / "harness"
FEEDTHROUGH = TARGET / "fmu" / "Feedthrough.fmu"
CONTROLLER = TARGET / "fmu" / "FormationController.fmu"
UNDER_CI = os.environ.get("CI") == "true"


def _require(path: Path, how: str) -> None:
    if not path.is_file():
        pytest.fail(f"{path} is missing: {how}")


def _controller_or_skip() -> Path:
    if CONTROLLER.is_file():
        return CONTROLLER
    if UNDER_CI:
        pytest.fail(f"{CONTROLLER} is missing (under CI=true that is a failure): "
                    "cargo run --release -p controller_fmu --bin pack")
    pytest.skip(f"{CONTROLLER} is not packed yet (branch fmu); "
                "cargo run --release -p controller_fmu --bin pack makes it")


def _write_table(path: Path, names, rows) -> None:
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in rows:
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def _read_harness_csv(path: Path):
    """The harness's CSV: quoted names, Python float literals, True/False (which fmpy's own
    read_csv cannot read, so it is parsed here)."""
    lines = path.read_text().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    convert = {"True": 1.0, "False": 0.0}
    rows = [[convert[c] if c in convert else float(c) for c in line.split(",")] for line in lines[1:]]
    return names, np.array(rows, dtype=np.float64).reshape(len(rows), len(names))


def _run_harness(fmu: Path, out: Path, *, start_time=None, stop_time=None, output_interval=None,
                 input_file=None, start_values=None, output=None):
    _require(HARNESS, "cargo build --release -p harness --bin harness")
    args = [str(HARNESS), "simulate", str(fmu), "--output-file", str(out)]
    for flag, value in [("--start-time", start_time), ("--stop-time", stop_time),
                        ("--output-interval", output_interval)]:
        if value is not None:
            args += [flag, repr(float(value))]
    if input_file is not None:
        args += ["--input-file", str(input_file)]
    for name, value in (start_values or {}).items():
        args += ["--start-value", f"{name}={value}"]
    for name in output or []:
        args += ["--output-variable", name]
    completed = subprocess.run(args, capture_output=True, text=True)
    assert completed.returncode == 0, f"{' '.join(args)}\n{completed.stderr}"
    return _read_harness_csv(out)


def _compare(fmu: Path, tmp_path: Path, **kwargs):
    """Simulate with fmpy and with the harness; assert the same columns and values."""
    input_file = kwargs.get("input_file")
    reference = simulate_fmu(
        str(fmu),
        start_time=kwargs.get("start_time"),
        stop_time=kwargs.get("stop_time"),
        output_interval=kwargs.get("output_interval"),
        input=read_csv(input_file) if input_file is not None else None,
        start_values=dict(kwargs.get("start_values") or {}),
        output=kwargs.get("output"),
    )
    names, values = _run_harness(fmu, tmp_path / "harness.csv", **kwargs)
    assert names == list(reference.dtype.names), "same columns in the same order"
    assert values.shape[0] == len(reference), \
        f"{values.shape[0]} rows from the harness, {len(reference)} from fmpy"
    worst = 0.0
    for j, name in enumerate(names):
        expected = reference[name].astype(np.float64)
        got = values[:, j]
        both_nan = np.isnan(expected) & np.isnan(got)
        error = np.where(both_nan, 0.0, np.abs(got - expected) / np.maximum(1.0, np.abs(expected)))
        k = int(np.argmax(error))
        assert error[k] <= TOLERANCE, \
            f"{name} at row {k} (t = {reference['time'][k]}): harness {got[k]!r}, fmpy {expected[k]!r}"
        worst = max(worst, float(error[k]))
    return reference, worst


# ---------------------------------------------------------------- Feedthrough


@pytest.fixture
def sim_feedthrough() -> Path:
    _require(FEEDTHROUGH, "cargo run --release -p feedthrough_fmu --bin pack_feedthrough")
    return FEEDTHROUGH


@pytest.fixture
def sim_feedthrough_input(tmp_path) -> Path:
    """Irregular rows, a repeated time (an event for every column), discrete changes between
    rows of the grid, a Boolean toggling, a tunable parameter changing mid-run, and a
    continuous signal with a kink."""
    names = ["time", "Float64_continuous_input", "Float64_discrete_input", "Int32_input",
             "Boolean_input", "Float64_tunable_parameter"]
    rows = [
        (0.0, 0.0, 1.0, 0, 0, 0.0),
        (0.13, 0.7, 1.0, 0, 0, 0.0),
        (0.37, math.sin(0.37) * 3, 2.5, 3, 1, 0.0),
        (0.5, -1.25, 2.5, 3, 1, 0.25),
        (0.5, 4.0, -7.0, -2, 0, 0.25),
        (0.91, 0.1, -7.0, -2, 1, 1.0 / 3.0),
        (1.3, 2.0, 0.125, 11, 1, 1.0 / 3.0),
        (1.7, 2.0, 0.125, 11, 0, -2.0),
    ]
    path = tmp_path / "feedthrough_input.csv"
    _write_table(path, names, rows)
    return path


def test_feedthrough_passes_fmpy_validate(sim_feedthrough):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(sim_feedthrough)) == []


def test_feedthrough_default_experiment(sim_feedthrough, sim_feedthrough_input, tmp_path):
    reference, worst = _compare(sim_feedthrough, tmp_path, input_file=sim_feedthrough_input)
    # The DefaultExperiment: 0 to 2 every 0.1, plus the input events (the FMU can vary its step).
    assert reference["time"][0] == 0.0 and reference["time"][-1] == 2.0
    assert 0.37 in list(reference["time"]) and 0.5 in list(reference["time"])
    # Sanity that the comparison saw the inputs: the outputs are not all constant.
    assert len(set(reference["Int32_output"])) >= 4
    assert worst <= TOLERANCE


@pytest.mark.parametrize("grid", [
    dict(start_time=0.05, stop_time=1.93, output_interval=0.07),
    dict(stop_time=3.0, output_interval=0.25),
    dict(start_time=0.5, stop_time=0.9, output_interval=0.01),
])
def test_feedthrough_other_grids(sim_feedthrough, sim_feedthrough_input, tmp_path, grid):
    _compare(sim_feedthrough, tmp_path, input_file=sim_feedthrough_input, **grid)


def test_feedthrough_start_values_and_output_variables(sim_feedthrough, sim_feedthrough_input, tmp_path):
    reference, _ = _compare(
        sim_feedthrough, tmp_path, input_file=sim_feedthrough_input,
        stop_time=1.5, output_interval=0.2,
        start_values={"Float64_fixed_parameter": "2.5", "Boolean_input": "true"},
        output=["Boolean_output", "Float64_parameter_sum", "Float64_continuous_output"],
    )
    assert list(reference.dtype.names) == ["time", "Float64_continuous_output",
                                          "Float64_parameter_sum", "Boolean_output"]
    assert reference["Float64_parameter_sum"][0] == 2.5


def test_feedthrough_without_input(sim_feedthrough, tmp_path):
    _compare(sim_feedthrough, tmp_path, start_values={"Int32_input": "-5"})


def test_string_outputs_are_left_out_as_fmpy_leaves_them_out(sim_feedthrough, tmp_path):
    # The Feedthrough FMU has a String output; fmpy records no String column, by default or
    # when asked for it, and neither does the harness (which says so on stderr).
    assert "String_output" in [
        v.name for v in read_model_description(str(sim_feedthrough)).modelVariables
        if v.causality == "output"
    ]
    reference, _ = _compare(sim_feedthrough, tmp_path, stop_time=0.5)
    assert "String_output" not in reference.dtype.names
    reference, _ = _compare(sim_feedthrough, tmp_path, stop_time=0.5,
                            output=["String_output", "Int32_output"])
    assert list(reference.dtype.names) == ["time", "Int32_output"]


# ---------------------------------------------------------------- controller FMU


def _neighbour_table(path: Path, model_description, stop_time: float) -> None:
    """Own vehicle on a straight line along x at 1 m/s; neighbour 1 on a circle of radius 3
    around (2, 4) at 0.4 rad/s, lost by the motion capture between 2.0 and 2.6 s; rows every
    0.1 s, so the 20 Hz grid interpolates between them."""
    names = {v.name for v in model_description.modelVariables}
    columns = {
        "x": lambda t: t,
        "y": lambda t: 0.0,
        "course": lambda t: 0.0,
        "speed": lambda t: 1.0,
        "turn_rate": lambda t: 0.0,
        "depth": lambda t: 1.0 + 0.1 * t,
        "nbr[1].x": lambda t: 2.0 + 3.0 * math.cos(0.4 * t),
        "nbr[1].y": lambda t: 4.0 + 3.0 * math.sin(0.4 * t),
        "nbr[1].course": lambda t: 0.4 * t + math.pi / 2,
        "nbr[1].valid": lambda t: 0.0 if 2.0 <= t < 2.6 else 1.0,
    }
    missing = [n for n in columns if n not in names]
    assert not missing, f"the controller FMU lacks the inputs {missing} of the API contract"
    present = list(columns)
    times = [round(0.1 * k, 10) for k in range(int(round(stop_time / 0.1)) + 1)]
    rows = [[t] + [columns[n](t) for n in present] for t in times]
    _write_table(path, ["time"] + present, rows)


def test_controller_with_a_scripted_neighbour(tmp_path):
    fmu = _controller_or_skip()
    md = read_model_description(str(fmu))
    input_file = tmp_path / "neighbour.csv"
    _neighbour_table(input_file, md, stop_time=5.0)
    reference, _ = _compare(fmu, tmp_path, input_file=input_file, stop_time=5.0, output_interval=0.05)
    assert len(reference) == 101


def test_controller_start_values_and_output_variables(tmp_path):
    fmu = _controller_or_skip()
    md = read_model_description(str(fmu))
    names = {v.name for v in md.modelVariables}
    input_file = tmp_path / "neighbour.csv"
    _neighbour_table(input_file, md, stop_time=3.0)
    start_values = {"K": "0.5", "use_observer": "true", "K1": "2.0"}
    output = ["turn_rate_cmd", "nbr[1].est_x", "nbr[1].est_y", "K_effective"]
    missing = [n for n in [*start_values, *output] if n not in names]
    assert not missing, f"the controller FMU lacks the names {missing} of the API contract"
    _compare(fmu, tmp_path, input_file=input_file, stop_time=3.0, output_interval=0.05,
             start_values=start_values, output=output)


def test_feedthrough_csv_is_pythons_text_byte_for_byte(sim_feedthrough, tmp_path):
    """Awkward doubles through the Feedthrough FMU: the harness's CSV is the bytes of fmpy's
    write_csv on fmpy's own result, and every Real cell is Python's repr of its value (ties
    between two shortest texts, subnormals, the notation's edges at 1e-5 and 1e16, -0.0)."""
    from fmpy.util import write_csv

    rng = np.random.default_rng(5)
    special = [755400863784801.25, 0.5e-4, 1e-5, 0.99999e-4, 1e-4, 1e16, 9999999999999998.0,
               1e15, 123456789012345680.0, 5e-324, -5e-324, 2.2250738585072014e-308,
               1.7976931348623157e308, -0.0, 0.0, 1.0, -2.5, 0.1, 1 / 3, 2.0 ** 53 + 2]
    bits = rng.integers(0, 2 ** 63, size=1500, dtype=np.uint64)
    bits |= rng.integers(0, 2, size=1500, dtype=np.uint64) << np.uint64(63)
    randoms = [float(v) for v in bits.view(np.float64) if math.isfinite(v)]
    decimals = [float(v) for v in rng.uniform(-1e3, 1e3, size=500)]
    values = special + randoms + decimals
    h = 0.01
    names = ["time", "Float64_continuous_input", "Float64_discrete_input"]
    rows = [(i * h, 0.0, v) for i, v in enumerate(values)]
    table = tmp_path / "awkward.csv"
    _write_table(table, names, rows)
    stop = (len(values) - 1) * h
    reference = simulate_fmu(str(sim_feedthrough), stop_time=stop, output_interval=h,
                             input=read_csv(table),
                             output=["Float64_discrete_output", "Float64_continuous_output"])
    expected = tmp_path / "fmpy.csv"
    write_csv(expected, reference)
    ours = tmp_path / "harness.csv"
    _run_harness(sim_feedthrough, ours, stop_time=stop, output_interval=h, input_file=table,
                 output=["Float64_discrete_output", "Float64_continuous_output"])
    assert ours.read_bytes() == expected.read_bytes()
    seen = set()
    for line in ours.read_text().splitlines()[1:]:
        for cell in line.split(","):
            assert repr(float(cell)) == cell, cell
            seen.add(float(cell))
    # The awkward values did come through (held by the discrete output).
    assert all(v in seen for v in special if v != 0.0)
