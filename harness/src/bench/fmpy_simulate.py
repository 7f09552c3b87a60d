"""Run by `harness bench`: time fmpy's simulate_fmu on one FMU and one input table.

Argument: a JSON object {"fmu", "input", "output", "stop_time", "output_interval",
"start_values", "repeat"}. Runs simulate_fmu once untimed (warm-up), then `repeat` times,
timing only the simulate_fmu call (the input is read once before), writes the last result
with fmpy's own write_csv to `output`, and prints {"fmpy": version, "seconds": [...]}.
"""

import json
import sys
import time

import fmpy
from fmpy import simulate_fmu
from fmpy.util import read_csv, write_csv


def main() -> None:
    args = json.loads(sys.argv[1])
    signals = read_csv(args["input"])

    def run():
        return simulate_fmu(
            args["fmu"],
            start_time=0.0,
            stop_time=args["stop_time"],
            output_interval=args["output_interval"],
            start_values=args["start_values"],
            input=signals,
        )

    result = run()
    seconds = []
    for _ in range(args["repeat"]):
        start = time.perf_counter()
        result = run()
        seconds.append(time.perf_counter() - start)
    write_csv(args["output"], result)
    print(json.dumps({"fmpy": fmpy.__version__, "seconds": seconds}))


if __name__ == "__main__":
    main()
