"""Stage `partition`: test set, server auxiliary set and non-IID robot shards for the focus ratio r.

Reads: seed, r, partition.*   Writes: data/shards/shards.json, data/shards/stats.csv
"""

import csv
from pathlib import Path

from fogl.cli import run
from fogl.config import Params, PartitionConfig, non_iid_ratio
from fogl.data.partition import make_partition, shard_statistics
from fogl.data.prepared import load_prepared
from fogl.io import atomic_dir, write_json

PREPARED = Path("data/prepared/cornell")
OUT = Path("data/shards")


def read_params(p: Params) -> tuple[PartitionConfig, float]:
    return PartitionConfig.from_params(p), non_iid_ratio(p)


def main() -> None:
    cfg, r = read_params(Params.load())
    categories = load_prepared(PREPARED).categories
    partition = make_partition(
        categories,
        cfg.n_robots,
        cfg.robot_categories,
        r,
        cfg.test_fraction,
        cfg.val_fraction,
        cfg.seed,
    )
    stats = shard_statistics(partition, categories)
    with atomic_dir(OUT) as tmp:
        write_json(tmp / "shards.json", partition)
        with (tmp / "stats.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(stats[0]), lineterminator="\n")
            writer.writeheader()
            writer.writerows(stats)
    sizes = [s["n_train"] + s["n_validation"] for s in stats]
    share = sum(s["dominant_share"] for s in stats) / len(stats)
    print(
        f"partition: r={r}, {len(stats)} robots holding {min(sizes)}-{max(sizes)} images (mean "
        f"dominant share {share:.2f}), test {len(partition['test'])}, auxiliary "
        f"{len(partition['auxiliary'])}"
    )


if __name__ == "__main__":
    run(main)
