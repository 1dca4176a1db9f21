"""Print the planning benchmark: python benchmarks/bench_planning.py [repeats]."""

import json
import sys

from repro.bench.planning import planning_benchmark

if __name__ == "__main__":
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(json.dumps(planning_benchmark(repeats=repeats), indent=2))
