"""Run a DVC command, time it and each stage it runs, and append the result to reports/timing.md.

    python tools/time_pipeline.py dvc repro
    python tools/time_pipeline.py dvc exp run -S r=0.75

A stage's time runs from DVC's "Running stage 'X'" line to the next such line (or the end), so it
includes DVC's own hashing and lock writing. The command's output is passed through unchanged.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "timing.md"
STAGE = re.compile(r"Running stage '([^']+)'")


def timed(cmd: list[str]) -> tuple[int, float, list[tuple[str, float]]]:
    """(exit status, total seconds, [(stage, seconds)]) of ``cmd``, echoing its output."""
    t0 = time.perf_counter()
    stages: list[list] = []
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1, cwd=ROOT
    )
    for line in proc.stdout:
        sys.stdout.write(line)
        m = STAGE.search(line)
        if m:
            now = time.perf_counter() - t0
            if stages:
                stages[-1][1] = now - stages[-1][1]
            stages.append([m.group(1), now])
    rc = proc.wait()
    total = time.perf_counter() - t0
    if stages:
        stages[-1][1] = total - stages[-1][1]
    return rc, total, [(name, s) for name, s in stages]


def budgets_text() -> str:
    """The budgets' seeds and schedules params.yaml held when the command ran."""
    from fogl.config import BUDGETS, Budget, Params

    p = Params.load(ROOT / "params.yaml")
    return "; ".join(f"{b} budget: {Budget.from_params(p, b).text()}" for b in BUDGETS)


def report(cmd: list[str], rc: int, total: float, stages: list[tuple[str, float]]) -> str:
    from fogl.reporting.measurement import machine

    when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"`{' '.join(cmd)}` — **{total / 60:.1f} min** wall ({total:.0f} s), exit status {rc}, "
        f"{when}, {machine()}. {budgets_text()}.",
        "",
    ]
    if stages:
        lines += ["| stage | wall time |", "|---|---|"] + [
            f"| `{name}` | {s / 60:.1f} min ({s:.0f} s) |" for name, s in stages
        ]
    else:
        lines += ["(no stage ran: everything was up to date)"]
    return "\n".join(lines) + "\n"


def main() -> None:
    cmd = sys.argv[1:] or ["dvc", "repro"]
    rc, total, stages = timed(cmd)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    previous = (
        OUT.read_text() if OUT.is_file() else "# Pipeline wall times (tools/time_pipeline.py)\n"
    )
    OUT.write_text(previous.rstrip("\n") + "\n\n" + report(cmd, rc, total, stages))
    print(f"time_pipeline: {' '.join(cmd)} took {total:.0f} s over {len(stages)} stages; {OUT}")
    sys.exit(rc)


if __name__ == "__main__":
    main()
