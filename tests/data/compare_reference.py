"""The 10^5-pose reference comparison: generate the cases once, compare the current code.

Usage::

    python tests/data/compare_reference.py --generate /tmp/ref1e5 --poses 100000
    python tests/data/compare_reference.py --compare /tmp/ref1e5
    python tests/data/compare_reference.py --compare tests/data/reference   # the 10^3 files

``--generate DIR`` writes the cases of ``make_reference.py`` (same robots, seeds, boxes,
objectives and models; the first 1000 poses are the committed ones) at ``--poses`` poses
into DIR, which should lie outside the repository (at 10^5 poses the files hold about
1 GB). Run it at the commit before a change. ``--compare DIR`` re-solves every stored pose
with the code of this checkout and prints, per case: rows, rows ``ok`` in both, the largest
relative differences of tensions, lengths and lowest points on those rows (``min-max``: its
largest tension only), the status flips and which statuses flipped, each flip with its
explanation. The rules are those of ``tests/test_reference.py`` (``reference_cases.py``); the
exit code is 1 when a case breaks them.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(1, str(HERE))

import make_reference  # noqa: E402
import reference_cases as rc  # noqa: E402


def compare(directory: Path, robots=None) -> list:
    """Compare every case stored in ``directory``; print the table; return the comparisons."""
    import explorer

    print(f"explorer from {Path(explorer.__file__).parent}, HEAD "
          f"{rc.git_state()['commit']}", flush=True)
    out = []
    for name in robots or rc.ROBOTS:
        case = rc.ROBOTS[name]
        df, meta = rc.load_reference(directory, name)
        robot = case.build()
        mismatch = rc.check_robot_numbers(case, robot, meta)
        if mismatch:
            raise SystemExit("\n".join(mismatch))
        start = time.perf_counter()
        for objective in rc.OBJECTIVES:
            for model in rc.MODELS:
                out.append(rc.compare_case(robot, df, objective, model, name))
        print(f"{name}: reference of commit {meta['git_commit'][:12]}, {meta['n_poses']} "
              f"poses, compared in {time.perf_counter() - start:.1f} s", flush=True)
    print(rc.format_table(out))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--generate", type=Path, metavar="DIR",
                        help="write the cases into DIR (outside the repository)")
    action.add_argument("--compare", type=Path, metavar="DIR",
                        help="compare the current code with the cases in DIR")
    parser.add_argument("--poses", type=int, default=100_000, help="poses per case (100000)")
    parser.add_argument("--allow-dirty", action="store_true",
                        help="generate even if explorer/ has uncommitted changes")
    parser.add_argument("--robot", action="append", choices=list(rc.ROBOTS),
                        help="only this robot (repeatable; default all)")
    args = parser.parse_args(argv)
    if args.generate:
        make_reference.generate(args.generate, args.poses, args.allow_dirty, args.robot)
        return 0
    comparisons = compare(args.compare, args.robot)
    failed = [c.label for c in comparisons if c.problems()]
    if failed:
        print(f"FAILED: {', '.join(failed)}")
        return 1
    print(f"all {len(comparisons)} cases within the rules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
