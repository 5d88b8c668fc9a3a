"""The public API's boundaries under many generated inputs: ``tests/test_bad_input.py`` run with
hypothesis' ``long`` profile (up to 1000 examples per test, new ones each run, where the unit
suite's ``ci`` profile runs 25 fixed ones). Prints, per test, how many inputs hypothesis generated
and how long it took, then the suite's verdict (aim: every test passes).

    .venv/bin/python benchmarks/bad_input.py [PYTEST ARGS ...]
"""

import os
import re
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).parents[1] / "tests" / "test_bad_input.py"
# hypothesis' statistics: "tests/test_bad_input.py::NAME:" then "- during generate phase (S
# seconds):" and "- N passing, M failing, and K invalid test cases"
_TEST = re.compile(r"^(\S+::\S+):\s*$")
_PHASE = re.compile(r"- during (\w+) phase \(([\d.]+) seconds\)")
_COUNTS = re.compile(r"- (\d+) passing, (\d+) failing, and (\d+) invalid")


def main() -> int:
    command = [sys.executable, "-m", "pytest", str(TESTS), "-q", "-p", "no:cacheprovider",
               "--hypothesis-show-statistics", *sys.argv[1:]]
    run = subprocess.run(command, capture_output=True, text=True,
                         env={**os.environ, "HYPOTHESIS_PROFILE": "long"})
    test, rows = None, {}
    for line in run.stdout.splitlines():
        line = line.strip()
        if match := _TEST.match(line):
            test = match.group(1).split("::", 1)[1]
            rows[test] = [0, 0, 0.0]
        elif test and (match := _PHASE.search(line)):
            rows[test][2] += float(match.group(2))
        elif test and (match := _COUNTS.search(line)):
            rows[test][0] += int(match.group(1)) + int(match.group(2))
            rows[test][1] += int(match.group(2))
    print(f"{'test':<88} {'inputs':>7} {'failing':>7} {'seconds':>8}")
    for name, (inputs, failing, seconds) in rows.items():
        print(f"{name:<88} {inputs:>7} {failing:>7} {seconds:>8.1f}")
    print(f"{sum(r[0] for r in rows.values())} generated inputs in all; "
          + run.stdout.strip().splitlines()[-1])
    if run.returncode:
        print(run.stdout[-4000:])
    return run.returncode


if __name__ == "__main__":
    sys.exit(main())
