"""The data folders of a deployment: one per robot (its training and validation images) and one
for the server (the test images, and the server's own set where the scenario has one).

:func:`split_for_deployment` cuts them from the prepared data along the partition the simulator
deals, so a deployed run and a simulated one see the same images. A robot with its own data
writes the same layout from a prepared Cornell-layout folder (:func:`write_robot`). Each folder
is a prepared dataset (:mod:`fogl.data.prepared`); a robot's also holds ``robot.json``.

    python -m fogl.deploy.folders deploy-data --r 1.0 --seed 0   # after `dvc repro prepare`
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..data.prepared import PreparedDataset, PreparedRoot, load_prepared, write_prepared
from ..errors import DataError
from ..federated.data import GraspData
from ..federated.robot import Robot
from ..federated.training import TrainConfig
from ..io import atomic_dir, read_json, write_json

ROBOT_FILE = "robot.json"  # {"robot": id, "dominant_category": name}
SERVER = "server"


def robot_folder(root: str | Path, robot: int) -> Path:
    return Path(root) / f"robot-{robot:02d}"


def write_subset(prepared: PreparedDataset, rows, out_dir: Path) -> None:
    rows = np.asarray(rows, dtype=np.int64)
    write_prepared(
        out_dir,
        list(prepared.rgb[rows]),
        list(prepared.depth[rows]),
        [prepared.positives(int(i)) for i in rows],
        [prepared.index[int(i)] for i in rows],
        {"images": len(rows), "rows": rows.tolist()},
    )


def write_robot(out_dir: Path, robot: int, dominant: str, train, validation) -> None:
    """A robot's folder: ``train`` and ``validation`` as (prepared dataset, rows) pairs."""
    with atomic_dir(out_dir) as tmp:
        write_subset(*train, tmp / "train")
        write_subset(*validation, tmp / "validation")
        write_json(tmp / ROBOT_FILE, {"robot": robot, "dominant_category": dominant})


def split_for_deployment(
    out: str | Path,
    cornell: PreparedDataset,
    partition: dict,
    heldout: PreparedDataset | None = None,
    server_set: PreparedDataset | None = None,
) -> list[Path]:
    """One folder per robot of ``partition`` and the server's folder under ``out``; the server
    keeps the test split, the held-out views and, for the Cornell scenario, the auxiliary images
    (``server_set``: another set of its own, e.g. the Jacquard-layout one). Returns the robots'
    folders."""
    out = Path(out)
    folders = []
    for r in partition["robots"]:
        folder = robot_folder(out, r["robot"])
        train, validation = (cornell, r["train"]), (cornell, r["validation"])
        write_robot(folder, r["robot"], r["dominant_category"], train, validation)
        folders.append(folder)
    with atomic_dir(out / SERVER) as tmp:
        write_subset(cornell, partition["test"], tmp / "test")
        if heldout is not None and len(heldout):
            write_subset(heldout, np.arange(len(heldout)), tmp / "heldout")
        if server_set is not None:
            write_subset(server_set, np.arange(len(server_set)), tmp / "auxiliary")
        elif partition.get("auxiliary"):
            write_subset(cornell, partition["auxiliary"], tmp / "auxiliary")
    return folders


def load_robot(folder: str | Path, cfg: TrainConfig, seed: int, device="cpu") -> Robot:
    """The robot whose folder this is, its images on ``device``."""
    folder = Path(folder)
    meta_file = folder / ROBOT_FILE
    if not meta_file.is_file():
        raise DataError(f"{meta_file}: missing (not a robot's data folder)")
    meta = read_json(meta_file)
    data = {
        part: GraspData.from_prepared(load_prepared(folder / part)).to(device)
        for part in ("train", "validation")
    }
    return Robot(
        int(meta["robot"]), data["train"], data["validation"], cfg, seed, meta["dominant_category"]
    )


def load_server_data(
    folder: str | Path, scenario: str, device="cpu"
) -> tuple[GraspData, GraspData | None]:
    """(test images, the server's own set or None) from the server's folder; the test images are
    the test split followed by the held-out views, as the simulator orders them."""
    folder = Path(folder)
    parts = [GraspData.from_prepared(load_prepared(folder / "test")).to(device)]
    if (folder / "heldout").is_dir():
        parts.append(GraspData.from_prepared(load_prepared(folder / "heldout")).to(device))
    test = GraspData.concat(parts)
    if scenario == "none":
        return test, None
    aux = folder / "auxiliary"
    if not aux.is_dir():
        raise DataError(f"{aux}: the {scenario!r} scenario needs the server's own set here")
    return test, GraspData.from_prepared(load_prepared(aux)).to(device)


def main() -> None:
    from ..config import Params
    from ..experiments.run import partition_for
    from ..experiments.settings import Settings

    ap = argparse.ArgumentParser(
        description="Data folders for a deployment, from data/prepared/sweep (the tables' budget)"
    )
    ap.add_argument("out", type=Path)
    ap.add_argument("--r", type=float, default=1.0, help="the partition's non-IID ratio")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenario", default="none", choices=("none", "cornell", "jacquard"))
    ap.add_argument("--params", default="params.yaml")
    args = ap.parse_args()
    settings = Settings.from_params(Params.load(args.params), "sweep").with_seed(args.seed)
    prepared = PreparedRoot.of_budget("sweep")
    cornell = load_prepared(prepared.cornell)
    has_heldout = (prepared.heldout / "rgb.npy").exists()
    heldout = load_prepared(prepared.heldout) if has_heldout else None
    server_set = load_prepared(prepared.jacquard) if args.scenario == "jacquard" else None
    partition = partition_for(cornell, settings.partition, args.r)
    if args.scenario == "none":
        partition = {**partition, "auxiliary": []}
    robots = split_for_deployment(args.out, cornell, partition, heldout, server_set)
    print(f"folders: {len(robots)} robots and the server's in {args.out}")


if __name__ == "__main__":
    main()
