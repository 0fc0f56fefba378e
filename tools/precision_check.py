"""Compare the generated tables with those of an earlier commit and write reports/precision.md.

    python tools/precision_check.py --before 8a31f92 --after 64bb5a6 --label "float32 -> bfloat16"

Written for the train.precision option (float32 tables at ``--before``, bfloat16 ones at
``--after``; without ``--after``, the working tree's reports/tables): per table the mean and
largest absolute difference of the accuracy cells, the mean signed difference, and how many of
the paper's claims hold at each side. The
tables come from git (``git show REV:reports/tables/...``), so both sides are files anyone can
regenerate with `dvc repro` at that commit.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import subprocess
import sys
from pathlib import Path

from fogl.reporting.measurement import difference_error, test_set_size

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "precision.md"


def read_at(rev: str | None, relative: str) -> str:
    if rev is None:
        return (ROOT / relative).read_text()
    return subprocess.run(
        ["git", "show", f"{rev}:{relative}"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout


def accuracy_cells(text: str) -> dict[tuple[str, str], float]:
    """{(algorithm, column): accuracy} of a table CSV (the long layout's mean over the seeds, or
    an older wide one), "-" cells left out."""
    rows = list(csv.DictReader(io.StringIO(text)))
    if rows and "mean" in rows[0]:
        return {(r["algorithm"], r["column"]): float(r["mean"]) for r in rows if r["mean"] != "-"}
    return {
        (row["algorithm"], col): float(v)
        for row in rows
        for col, v in row.items()
        if col != "algorithm" and v != "-"
    }


def row_kind(algorithm: str) -> str:
    if algorithm.startswith("FOGL"):
        return "FOGL-*"
    return "Oracle, Ensemble" if algorithm in ("Oracle", "Ensemble") else "federated baselines"


def compare(before: dict, after: dict, tolerance: float) -> dict:
    if before.keys() != after.keys():
        raise SystemExit(f"the tables have different cells: {sorted(before.keys() ^ after.keys())}")
    diffs = {k: after[k] - before[k] for k in before}
    worst = max(diffs, key=lambda k: abs(diffs[k]))
    n = len(diffs)
    return {
        "cells": n,
        "mean_abs": sum(abs(d) for d in diffs.values()) / n,
        "mean": sum(diffs.values()) / n,
        "within": sum(abs(d) <= tolerance for d in diffs.values()),
        "worst": worst,
        "worst_diff": diffs[worst],
        "diffs": diffs,
    }


def claim_verdicts(claims: list[dict]) -> dict[str, str]:
    """Claim -> its verdict, the A/A rows left out. A claims file of the earlier layout (a
    ``holds_in_ours`` flag, no ``verdict``) reads as holds / does not hold."""
    out = {}
    for c in claims:
        if c.get("aa_check"):
            continue
        verdict = c["verdict"] if "verdict" in c else ("holds" if c["holds_in_ours"] else "not")
        out[c.get("id", c["claim"])] = verdict
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="git revision of the earlier tables")
    ap.add_argument(
        "--after", default=None, help="git revision of the later tables (default: the working tree)"
    )
    ap.add_argument("--label", default="", help="what changed between the two (for the report)")
    args = ap.parse_args()
    n_test = test_set_size(ROOT)
    tol = difference_error(n_test)
    lines = [
        f"# Tables before and after: {args.label or args.before}",
        "",
        f"Command: `python tools/precision_check.py --before {args.before}"
        + (f" --after {args.after}" if args.after else "")
        + (f' --label "{args.label}"' if args.label else "")
        + "`. "
        f"Before: the tables committed at `{args.before}`; after: "
        + (
            f"those committed at `{args.after}`"
            if args.after
            else "reports/tables as generated now"
        )
        + ". Differences in "
        f"accuracy points (after minus before). On {n_test} test images the binomial standard "
        f"error of the difference of two accuracies near 50% is {tol:.1f} points: the column "
        "'within' counts the cells that moved less than that.",
        "",
        f"| table | cells | mean abs. difference | mean difference | within {tol:.1f} points "
        "| largest difference |",
        "|---|---|---|---|---|---|",
    ]
    totals, by_kind = [], {}
    for t in (2, 3, 4, 5, 6):
        rel = f"reports/tables/table{t}.csv"
        c = compare(
            accuracy_cells(read_at(args.before, rel)), accuracy_cells(read_at(args.after, rel)), tol
        )
        for (algorithm, _), d in c["diffs"].items():
            by_kind.setdefault(row_kind(algorithm), []).append(d)
        totals.append(c)
        (alg, col), d = c["worst"], c["worst_diff"]
        lines.append(
            f"| {t} | {c['cells']} | {c['mean_abs']:.2f} | {c['mean']:+.2f} | {c['within']} "
            f"| {d:+.2f} ({alg}, {col}) |"
        )
    n = sum(c["cells"] for c in totals)
    lines.append(
        f"| all | {n} | {sum(c['mean_abs'] * c['cells'] for c in totals) / n:.2f} "
        f"| {sum(c['mean'] * c['cells'] for c in totals) / n:+.2f} | "
        f"{sum(c['within'] for c in totals)} | |"
    )
    lines += [
        "",
        "By row (cells that appear in several tables count once per table):",
        "",
        "| rows | cells | mean abs. difference | mean difference |",
        "|---|---|---|---|",
    ]
    for kind, d in sorted(by_kind.items()):
        lines.append(
            f"| {kind} | {len(d)} | {sum(abs(x) for x in d) / len(d):.2f} "
            f"| {sum(d) / len(d):+.2f} |"
        )
    claims = [
        json.loads(read_at(rev, "reports/tables/claims.json")) for rev in (args.before, args.after)
    ]
    verdicts = [claim_verdicts(cl) for cl in claims]
    held = [sum(v == "holds" for v in vs.values()) for vs in verdicts]
    changed = [k for k in verdicts[0] if k in verdicts[1] and verdicts[0][k] != verdicts[1][k]]
    lines += [
        "",
        f"Paper claims that hold in ours: {held[0]} of {len(verdicts[0])} before, "
        f"{held[1]} of {len(verdicts[1])} after.",
    ]
    if changed:
        lines += ["", "Claims whose verdict changed:", ""] + [f"- {c}" for c in changed]
    OUT.write_text("\n".join(lines) + "\n")
    print(f"precision_check: {n} cells compared; report {OUT}")


if __name__ == "__main__":
    sys.exit(main())
