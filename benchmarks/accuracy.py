"""Speed against accuracy for every evaluation method, measured in one run (not a test).

Writes the two charts (throughput vs max error; relative error vs condition number with the
methods' bounds) and the JSON of every measured row. Same as `bezcore bench accuracy`; see
bezcore/bench/accuracy.py for what is measured and against which reference.

    python benchmarks/accuracy.py [--degrees 3,5,10,20] [--precision float32,float64]
        [-o benchmarks/results/accuracy.png] [--json benchmarks/results/accuracy.json]
"""
import sys

from bezcore.cli import main

if __name__ == "__main__":
    args = sys.argv[1:]
    if "-o" not in args and "--output" not in args:
        args += ["-o", "benchmarks/results/accuracy.png"]
    if "--json" not in args:
        args += ["--json", "benchmarks/results/accuracy.json"]
    sys.exit(main(["bench", "accuracy"] + args))
