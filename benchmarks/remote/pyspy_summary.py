"""Where a job's wall time went, from py-spy's collapsed stacks (``run.sh`` with ``PYSPY=1``).

Each line of py-spy's raw output is one distinct stack (frames joined by ``;``) and its sample
count. This prints, as shares of the main thread's samples: inclusive time per function of the
project (``dexfactory/``, ``benchmarks/``), and self time per leaf frame (where the thread sat:
a numpy call, a wait on the device inside ``np.asarray``, a compile). Optionally as JSON.

    python benchmarks/remote/pyspy_summary.py remote-out/pyspy-2.txt --json profile.json
"""

from __future__ import annotations

import argparse
import collections
import json
import re
from pathlib import Path

_FRAME = re.compile(r"^(?P<func>.+?) \((?P<file>[^:()]+)(?::(?P<line>\d+))?\)$")


def parse(path: Path) -> list[tuple[list[str], int]]:
    """(frames, samples) per stack line, each frame ``func (file)`` without its line number.

    Args:
      path: py-spy ``--format raw`` output.

    Returns:
      The stacks, root first.
    """
    stacks = []
    for line in path.read_text(errors="replace").splitlines():
        head, _, count = line.rpartition(" ")
        if not head or not count.isdigit():
            continue
        frames = []
        for f in head.split(";"):
            m = _FRAME.match(f.strip())
            frames.append(f"{m['func']} ({m['file']})" if m else f.strip())
        stacks.append((frames, int(count)))
    return stacks


def summarise(stacks, project=("dexfactory/", "benchmarks/"), top: int = 40) -> dict:
    """Inclusive shares of project functions and self shares of leaf frames.

    Only stacks through the job's main entry (``run_job``) count, so start-up, imports and
    other threads do not dilute the shares.

    Args:
      stacks: from :func:`parse`.
      project: path fragments of the frames counted as the project's.
      top: rows kept per table.

    Returns:
      ``{"samples", "inclusive": [(frame, share)], "self": [(frame, share)]}``.
    """
    job = [(f, n) for f, n in stacks if any(x.startswith("run_job ") for x in f)]
    total = sum(n for _, n in job) or 1
    inclusive: collections.Counter = collections.Counter()
    leaf: collections.Counter = collections.Counter()
    for frames, n in job:
        for name in dict.fromkeys(x for x in frames if any(p in x for p in project)):
            inclusive[name] += n
        leaf[frames[-1]] += n
    return {
        "samples": total,
        "inclusive": [(k, v / total) for k, v in inclusive.most_common(top)],
        "self": [(k, v / total) for k, v in leaf.most_common(top)],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("raw", type=Path)
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    s = summarise(parse(args.raw), top=args.top)
    print(f"{s['samples']} samples in run_job")
    for title in ("inclusive", "self"):
        print(f"\n{title}:")
        for name, share in s[title]:
            print(f"  {100 * share:5.1f} %  {name}")
    if args.json:
        args.json.write_text(json.dumps(s, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
