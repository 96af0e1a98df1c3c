"""The basin of attraction of the chapter-4 smooth stabiliser (4.2.1), from Python.

Sweeps the initial states x2(0) x x3(0) of `ch4_smooth` (x1(0) = 0, the singular start of
section 4.5), prints the settling-time map as text and the success rate, writes the sweep's
files (runs.csv, runs.parquet, summary.json) into --out, and runs the slowest cell once more to
look at its time series.

    python examples/sweep_basin.py --out basin --size 16
"""

import argparse
import json
import os

import nhsim

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="basin", help="the sweep's directory")
parser.add_argument("--size", type=int, default=16, help="cells per axis")
parser.add_argument("--duration", type=float, default=12.0, help="seconds per run")
args = parser.parse_args()

grid = f"-2:2:{args.size}"
df = nhsim.sweep("ch4_smooth", vary={"initial_state.1": grid, "initial_state.2": grid},
                 set={"sim.dt": 0.005}, duration=args.duration, success="settling_time_2pct < 10",
                 out=args.out, pandas=True)
table = df.pivot(index="initial_state.2", columns="initial_state.1", values="settling_time_2pct")
print("settling time (2 %) over x2(0) (columns) x x3(0) (rows), s:")
print(table.iloc[::-1].round(1).to_string())
with open(os.path.join(args.out, "summary.json")) as f:
    summary = json.load(f)
print(f"success (settles within 10 s): {100 * summary['success']['rate']:.1f} % of {summary['runs']} runs")

slowest = df.loc[df["settling_time_2pct"].idxmax()]
run = nhsim.run("ch4_smooth", set={"sim.dt": 0.005, "initial_state.1": slowest["initial_state.1"],
                                   "initial_state.2": slowest["initial_state.2"]}, duration=args.duration)
print(f"slowest cell x(0) = {run.results['initial_state']}: settles at {run.results['settling_time_2pct']} s, "
      f"peak |u2| = {run.results['peak_u2']:.3f}; x3 ends at {run.columns['x3'][-1]:.2e}")
