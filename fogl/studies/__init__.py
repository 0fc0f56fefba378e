"""Studies the docs and the benchmark's choices rest on, run as stages of ``studies/dvc.yaml``
apart from the tables (``dvc repro studies/dvc.yaml``): each a set of independent tasks on a
process pool, their per-seed figures, and a report.

On the calibration draw: :mod:`.calibration` (the benchmark against published figures, the A/A
spread and the seeds' power), :mod:`.convergence` (what the default budget loses against 2x and
4x its rounds) and :mod:`.backbone_budget` (the regressors' Oracle against their budget). On the
tables' benchmark, a result: :mod:`.fogl_mechanism` (what FOGL's steps did). :mod:`.common`: what
they share."""
