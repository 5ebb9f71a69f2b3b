"""One `simulate` of a scene file, its summary printed as the CLI's `--format json` prints it: the
Python side of the README's process-level comparison with the CLI (run from a scratch folder with
`python -P`, so that the installed package is imported, not the source tree's):

    farm-bench -n 31 --vs 'microlancet simulate cheap.toml --no-record --format json' -- \
        python -P bench_simulate.py cheap.toml
"""

import json
import sys

import microlancet as ml

print(json.dumps(ml.simulate(ml.Scene.load(sys.argv[1])).summary))
