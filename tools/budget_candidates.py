"""Every budget candidate tried, and the two budgets the stated rules choose from them, written to
reports/budget_candidates.json and, rendered, .md beside it (the calibration report renders it
too; fogl.studies.budgets holds the rules).

    python tools/budget_candidates.py \
        --study reports/scale_check_study.json --sweep reports/scale_check_sweep.json \
        --timed-sweep reports/sweep_cost.json --intel-fedavg "32 px, 20 x 5=137"

``--study`` / ``--sweep``: tools/scale_check.py records (Oracle and FedAvg on the calibration
draw, with each cell's time; a setting run in several records has its seeds pooled), the
candidates for that role. ``--timing``: scale_check records run with nothing else on the machine;
a setting they hold takes its cells' times from them alone (the accuracies stay the pooled
records'). ``--timed-sweep``: a tools/sweep_cost.py record whose tables' cells
were timed, at the sweep candidate ``--timed-as`` names: it scales to every sweep candidate by
that candidate's FedAvg cell over the named one's, both from the candidates' records (timed alike,
so what else ran on the machine cancels in the ratio). ``--intel-fedavg``: a
setting's FedAvg cell time (s) measured on the two-core Intel machine, which carries this
machine's times there (1 where this is that machine).
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

from fogl.reporting.intervals import mean_ci
from fogl.reporting.measurement import machine
from fogl.studies.budgets import Candidate, choose_study, choose_sweep, render

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "budget_candidates.json"
FEDAVG_KIND = "fedavg|r=1|server=none|grconvnet|init=scratch"


def timed_alone(records: list[dict]) -> dict[str, dict]:
    """Per setting, its cells' mean times from the timing records."""
    out = {}
    for c in pooled(records, "timing"):
        out[c["name"]] = c["seconds"]
    return out


def pooled(records: list[dict], role: str) -> list[dict]:
    """One candidate per setting name, its seeds pooled over the records (a seed once)."""
    by_name: dict[str, dict] = {}
    for rec in records:
        for s in rec["settings"]:
            c = by_name.setdefault(
                s["setting"],
                {"name": s["setting"], "role": role, "overrides": s["overrides"], "runs": {}},
            )
            secs = s["seconds"]
            for k, seed in enumerate(s["seeds"]):
                c["runs"][seed] = {
                    "oracle": s["oracle"][k],
                    "fedavg_iid": s["fedavg_iid"][k],
                    "fedavg_r1": s["fedavg_r1"][k],
                    "oracle_s": secs["oracle"][k],
                    "fedavg_s": secs["fedavg"][2 * k : 2 * k + 2],
                    "fogl_s": secs["fogl_fedavg"][k] if secs["fogl_fedavg"] else None,
                }
    out = []
    for c in by_name.values():
        seeds = sorted(c["runs"])
        runs = [c["runs"][s] for s in seeds]
        fogl = [r["fogl_s"] for r in runs if r["fogl_s"] is not None]
        out.append(
            {
                "name": c["name"],
                "role": role,
                "overrides": c["overrides"],
                "seeds": seeds,
                **{k: [r[k] for r in runs] for k in ("oracle", "fedavg_iid", "fedavg_r1")},
                "seconds": {
                    "oracle": mean_ci(r["oracle_s"] for r in runs).mean,
                    "fedavg": mean_ci(t for r in runs for t in r["fedavg_s"]).mean,
                    "fogl": mean_ci(fogl).mean if fogl else None,
                },
            }
        )
    return out


def git_head() -> str:
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True)
    return out.stdout.decode().strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--study", nargs="+", required=True, help="scale_check records (study)")
    ap.add_argument("--sweep", nargs="+", required=True, help="scale_check records (sweep)")
    ap.add_argument("--timing", nargs="*", default=[], help="scale_check records timed alone")
    ap.add_argument("--timed-sweep", required=True, help="a sweep_cost record")
    ap.add_argument("--timed-as", required=True, help="the sweep candidate it timed")
    ap.add_argument("--intel-fedavg", required=True, help='"setting=seconds" on the Intel machine')
    ap.add_argument("--sweep-seeds", type=int, default=1, help="the sweep budget's seeds")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    load = lambda paths: [json.loads(Path(p).read_text()) for p in paths]  # noqa: E731
    cands = pooled(load(args.study), "study") + pooled(load(args.sweep), "sweep")
    alone = timed_alone(load(args.timing))
    for c in cands:
        if c["name"] in alone:
            c["seconds"] = {**alone[c["name"]], "timed_alone": True}
    cost = json.loads(Path(args.timed_sweep).read_text())
    reference = next(c for c in cands if c["name"] == args.timed_as and c["role"] == "sweep")
    timed = {
        "candidate": args.timed_as,
        "source": str(Path(args.timed_sweep).relative_to(ROOT))
        if Path(args.timed_sweep).resolve().is_relative_to(ROOT)
        else args.timed_sweep,
        "overrides": cost["overrides"],
        "fedavg_seconds": reference["seconds"]["fedavg"],
        "fedavg_seconds_timed": next(k for k in cost["sweep"]["kinds"] if k["cell"] == FEDAVG_KIND)[
            "seconds"
        ],
        "seed_seconds": cost["sweep"]["seed_seconds"],
    }
    name, _, intel = args.intel_fedavg.rpartition("=")
    here = next(c for c in cands if c["name"] == name)["seconds"]["fedavg"]
    factor = float(intel) / here
    objs = [Candidate.from_record(c) for c in cands]
    study, why_study = choose_study([c for c in objs if c.role == "study"], factor)
    sweep, why_sweep = choose_sweep(
        [c for c in objs if c.role == "sweep"], study, timed, factor, args.sweep_seeds
    )
    record = {
        "command": "python tools/budget_candidates.py ...",
        "machine": machine(),
        "intel_per_here": factor,
        "factor_source": f"its FedAvg cell at {name}: {float(intel):g} s there, {here:.0f} s here",
        "timed_sweep": timed,
        "sweep_seeds": args.sweep_seeds,
        "candidates": cands,
        "study": {"name": study.name, "why": why_study},
        "sweep": {"name": sweep.name, "why": why_sweep},
        "recorded_at": git_head(),
    }
    record["command"] = "python tools/budget_candidates.py " + " ".join(
        f"--{k.replace('_', '-')} {' '.join(v) if isinstance(v, list) else v}"
        for k, v in vars(args).items()
        if k != "out"
    )
    out = Path(args.out)
    out.write_text(json.dumps(record, indent=1) + "\n")
    title = "# The two budgets: every candidate tried, on the calibration draw"
    out.with_suffix(".md").write_text("\n".join([title, "", *render(record)[2:]]) + "\n")
    print(f"budget_candidates: study budget {study.name}; sweep budget {sweep.name}")


if __name__ == "__main__":
    main()
