"""REINFORCE on the harder robot to the shipped figure, now and before the episodes were played in
lockstep with a batched policy: the shipped recipe
(sbrlib.course.maintainer.registry.RECIPES["improved"], 6000 episodes from the shipped imitation
network) retrained by ``python -m sbrlib.course.maintainer.shipped improved`` on this checkout and
on an earlier commit (default BEFORE, checked out into a temporary git worktree, which it removes at
the end), one after the other in the same run. Prints each one's training seconds and the figure it
reached on the 250 held-out harder episodes, whether the two trained networks are the same bit for
bit, and the ratio of the times (aim: at most 0.5).

    .venv/bin/python benchmarks/reinforce_speed.py [COMMIT]
"""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "d3ca8b7"  # main before issue 19: one observation per step through every layer
TRAINED = re.compile(r"improved: .* in (\d+) s")


def retrain(checkout: Path, out: Path) -> tuple[float, str]:
    """Retrain "improved" with the sbrlib of ``checkout`` into ``out``; (seconds, score line)."""
    result = subprocess.run(
        [sys.executable, "-m", "sbrlib.course.maintainer.shipped", "improved", "--out", str(out)],
        cwd=checkout, env={"PYTHONPATH": str(checkout), "PATH": "/usr/bin:/bin"},
        capture_output=True, text=True, check=True)
    seconds = float(TRAINED.search(result.stdout).group(1))
    score = next(line for line in result.stdout.splitlines() if line.startswith("improved "))
    return seconds, score


def main() -> None:
    before = sys.argv[1] if len(sys.argv) > 1 else BEFORE
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        old = folder / "before"
        subprocess.run(["git", "worktree", "add", "--detach", str(old), before], cwd=ROOT,
                       check=True, capture_output=True)
        try:
            runs = {"this checkout": retrain(ROOT, folder / "now"),
                    f"commit {before}": retrain(old, folder / "then")}
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT,
                           check=True)
        now, then = (torch.load(folder / name / "improved.pt") for name in ("now", "then"))
        same = now.keys() == then.keys() and all(torch.equal(now[k], then[k]) for k in now)
    for name, (seconds, score) in runs.items():
        print(f"{name:<18} {seconds:5.0f} s   {score}")
    (now_s, _), (then_s, _) = runs.values()
    print(f"time ratio {now_s / then_s:.2f} (aim <= 0.50); the two networks are "
          f"{'the same bit for bit' if same else 'different'}")


if __name__ == "__main__":
    main()
