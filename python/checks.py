"""What the check scripts of the test command share: one line per check ("ok" or "FAIL",
its name, what was measured), the closing "N passed, N failed" that scripts/tally.py counts,
and an exit code that is non-zero when any check failed (or none ran)."""

import json
import sys

results = []


def check(name, ok, detail=""):
    results.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}{': ' + detail if detail else ''}", flush=True)
    return bool(ok)


def finish():
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    sys.exit(0 if results and passed == len(results) else 1)


def front_points(path):
    """The points of a pareto.json ({"run": ..., "points": [...]}; earlier builds wrote the
    bare list)."""
    data = json.load(open(path))
    return data["points"] if isinstance(data, dict) else data
