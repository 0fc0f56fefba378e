"""Run the pipeline with a profile: a YAML file of params that differ from params.yaml, passed
to `dvc exp run` as -S overrides so that DVC tracks them (`dvc exp show` lists them) and reruns
what they affect.

    python tools/run_profile.py profiles/paper.yaml            # the paper's scale (GPUs)
    python tools/run_profile.py profiles/paper.yaml --dry-run  # print the command only
    python tools/run_profile.py profiles/paper.yaml -- --queue # extra arguments for dvc exp run

Every key of the profile must exist in params.yaml, and the merged params must validate (the
same checks as the stages'), before anything runs.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fogl.config import Params  # noqa: E402
from fogl.errors import ConfigError  # noqa: E402
from tools.scripts import load_script  # noqa: E402


def flatten(tree: dict, prefix: str = "") -> dict[str, object]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (lists are values)."""
    out = {}
    for key, value in tree.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, dotted + "."))
        else:
            out[dotted] = value
    return out


def profile_command(profile: Path, params_path: Path, extra: list[str]) -> list[str]:
    """The `dvc exp run` command of ``profile``, after checking it against ``params_path``: every
    key must exist there, and the merged params must pass the validate stage's checks."""
    tree = yaml.safe_load(profile.read_text()) or {}
    if not isinstance(tree, dict):
        raise ConfigError(f"{profile}: expected a mapping of params sections")
    overrides = flatten(tree)
    merged = Params.load(params_path).with_overrides(overrides, str(profile))
    load_script("stages/validate.py").read_params(merged)
    # -S values are read as YAML: numbers, booleans and lists as JSON writes them, strings bare
    text = {k: v if isinstance(v, str) else json.dumps(v) for k, v in overrides.items()}
    sets = [a for k, v in text.items() for a in ("-S", f"{k}={v}")]
    return ["dvc", "exp", "run", "-n", f"profile-{profile.stem}", *sets, *extra]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("profile", type=Path)
    ap.add_argument("--dry-run", action="store_true", help="print the command, run nothing")
    ap.add_argument("extra", nargs="*", help="after --: arguments for dvc exp run")
    args = ap.parse_args()
    try:
        cmd = profile_command(args.profile, ROOT / "params.yaml", args.extra)
    except ConfigError as err:
        sys.exit(f"run_profile: {err}")
    print(shlex.join(cmd))
    if not args.dry_run:
        sys.exit(subprocess.run(cmd, cwd=ROOT).returncode)


if __name__ == "__main__":
    main()
