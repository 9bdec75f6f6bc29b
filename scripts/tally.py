"""Counts the checks a test step ran, from its log: the "test result: ... N passed; N failed"
lines of cargo test (one per test binary) and the "N passed, N failed" closing lines of the
project's check scripts. A step that prints neither counts as one check, passed when its
exit code is 0. A step that exits non-zero with no failure counted adds one failure (it died
before its own summary).

Usage: python3 scripts/tally.py LOG EXIT_CODE    (prints "PASSED FAILED")
"""

import re
import sys

CARGO = re.compile(r"test result: \w+\. (\d+) passed; (\d+) failed")
PLAIN = re.compile(r"^(?:[\w-]+: )?(\d+) passed, (\d+) failed")


def main():
    text = open(sys.argv[1], encoding="utf-8", errors="replace").read()
    rc = int(sys.argv[2])
    counts = [(int(p), int(f)) for p, f in CARGO.findall(text)]
    counts += [(int(m.group(1)), int(m.group(2))) for m in map(PLAIN.match, text.splitlines()) if m]
    if not counts:
        print(*((1, 0) if rc == 0 else (0, 1)))
        return
    passed, failed = sum(p for p, _ in counts), sum(f for _, f in counts)
    if rc != 0 and failed == 0:
        failed = 1
    print(passed, failed)


if __name__ == "__main__":
    main()
