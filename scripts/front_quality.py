#!/usr/bin/env python3
"""How good a Pareto front each search method finds, for its evaluations and its wall time:
runs `seatrig.front_quality` (methods x budgets x seeds on the default excitation and on the
report's shock floor) and writes front_quality.json and front_quality.png.

    python scripts/front_quality.py [--out DIR] [--workers N] [--quick]

Runs are kept in DIR (one folder each); running it again resumes where it stopped.
"""

import sys

from seatrig.front_quality import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
