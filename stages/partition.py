"""Stage `partition`: test set, server auxiliary set and non-IID robot shards for the focus ratio r,
one partition per seed of the study budget (the focus experiment's).

Reads: study_budget.seeds, r, partition.*   Writes: data/shards/seed-<s>/shards.json, .../stats.csv
"""

import csv
from pathlib import Path

from fogl.cli import run
from fogl.config import Params, PartitionConfig, non_iid_ratio, seed_list
from fogl.data.partition import make_partition, shard_statistics
from fogl.data.prepared import PreparedRoot, load_prepared
from fogl.io import atomic_dir, seed_path, write_json

PREPARED = PreparedRoot.of_budget("study").cornell
OUT = Path("data/shards")


def read_params(p: Params) -> tuple[PartitionConfig, float, tuple[int, ...]]:
    seeds = seed_list(p.section("study_budget"))
    return PartitionConfig.from_params(p, seeds[0]), non_iid_ratio(p), seeds


def main() -> None:
    cfg, r, seeds = read_params(Params.load())
    categories = load_prepared(PREPARED).categories
    with atomic_dir(OUT) as tmp:
        for seed in seeds:
            partition = make_partition(
                categories,
                cfg.n_robots,
                cfg.robot_categories,
                r,
                cfg.test_fraction,
                cfg.val_fraction,
                seed,
            )
            stats = shard_statistics(partition, categories)
            out = seed_path(tmp, seed)
            out.mkdir()
            write_json(out / "shards.json", partition)
            with (out / "stats.csv").open("w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=list(stats[0]), lineterminator="\n")
                writer.writeheader()
                writer.writerows(stats)
    sizes = [s["n_train"] + s["n_validation"] for s in stats]
    share = sum(s["dominant_share"] for s in stats) / len(stats)
    print(
        f"partition: r={r}, seeds {list(seeds)}; seed {seeds[-1]}: {len(stats)} robots holding "
        f"{min(sizes)}-{max(sizes)} images (mean dominant share {share:.2f}), test "
        f"{len(partition['test'])}, auxiliary {len(partition['auxiliary'])}"
    )


if __name__ == "__main__":
    run(main)
