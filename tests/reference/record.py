"""Re-record the golden outputs of tests/reference/ (on purpose: the tests never write them).

Run ``python3 tests/reference/record.py`` (about 3 s) after a deliberate change of the
physics or of the numerics, read ``git diff tests/reference`` (every number of a run is on a
line of its own), and commit the new files with the change that explains them. Pass file
names to re-record some only, e.g. ``python3 tests/reference/record.py table3_order25.json``.
The timings in the files (``solve_time_s``, ``wall_time_s``: never compared) are set to 0, so
that re-recording without a change leaves no diff.
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from golden_cases import CASES, REFERENCE  # noqa: E402

from pbmva_exudyn.files import write_json  # noqa: E402
from pbmva_exudyn.study.check import UNCOMPARED  # noqa: E402


def _zero_timings(value):
    if isinstance(value, dict):
        return {k: 0.0 if k in UNCOMPARED else _zero_timings(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_zero_timings(v) for v in value]
    return value


def main(names):
    unknown = sorted(set(names) - set(CASES))
    if unknown:
        sys.exit(f"record.py: unknown reference {', '.join(unknown)} (known: {', '.join(CASES)})")
    for name in names or CASES:
        run, save = CASES[name]
        path = REFERENCE / name
        save(run(), path)
        write_json(path, _zero_timings(json.loads(path.read_text())))
        print(f"record.py: wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
