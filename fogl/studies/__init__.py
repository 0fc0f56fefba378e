"""Studies the docs and the benchmark's choices rest on, run as stages of ``studies/dvc.yaml``
apart from the tables (``dvc repro studies/dvc.yaml``): each a set of independent tasks on a
process pool, their per-seed figures, and a report."""
