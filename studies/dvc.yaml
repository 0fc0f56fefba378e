# The studies the docs quote and the benchmark's choices rest on, apart from the tables:
# `dvc repro studies/dvc.yaml` runs them (one: `dvc repro studies/dvc.yaml:calibration`); the
# default `dvc repro` does not, and `dvc status` shows when one is stale. The calibration,
# convergence and backbone_budget stages run on the calibration draw; fogl_mechanism reports a
# result and runs on the tables' benchmark. Every stage runs from the repository root
# (wdir: ..), so its paths and params.yaml are the root's. As in dvc.yaml, deps list exactly
# the fogl/ modules each stage script runs and params exactly the keys its read_params() reads;
# tests/test_pipeline_files.py checks both against the code.
stages:
  # ---------------------------------------------------------------- the calibration draw
  # The synthetic benchmark drawn with calibration.generate_seed (never generate.seed), generated
  # and prepared as the generate and prepare stages do for the tables (both budgets' sizes).
  calibration_generate:
    wdir: ..
    cmd: python studies/stages/calibration_generate.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/categories.py
      - fogl/data/cornell.py
      - fogl/data/cornell_objects.csv
      - fogl/data/images.py
      - fogl/data/issues.py
      - fogl/data/jacquard.py
      - fogl/data/synthetic
      - fogl/errors.py
      - fogl/grasp
      - fogl/io.py
      - studies/stages/calibration_generate.py
      - results/validated.txt
    params:
      - calibration.generate_seed
      - generate.cornell_views_per_object
      - generate.heldout_views_per_object
      - generate.jacquard_objects
      - generate.jacquard_scenes_per_object
      - generate.jacquard_size_px
      - generate.workers
    outs:
      - data/calibration/raw/synthetic-cornell
      - data/calibration/raw/synthetic-jacquard

  calibration_prepare:
    wdir: ..
    cmd: python studies/stages/calibration_prepare.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/categories.py
      - fogl/data/cornell.py
      - fogl/data/cornell_objects.csv
      - fogl/data/images.py
      - fogl/data/issues.py
      - fogl/data/jacquard.py
      - fogl/data/prepare.py
      - fogl/data/prepared.py
      - fogl/errors.py
      - fogl/grasp
      - fogl/io.py
      - studies/stages/calibration_prepare.py
      - results/validated.txt
      - data/calibration/raw/synthetic-cornell
      - data/calibration/raw/synthetic-jacquard
    params:
      - data.category_map
      - data.jacquard_depth
      - prepare
      - study_budget.size_px
      - sweep_budget.size_px
    outs:
      - data/calibration/prepared/study/cornell
      - data/calibration/prepared/study/cornell-heldout
      - data/calibration/prepared/study/jacquard
      - data/calibration/prepared/sweep/cornell
      - data/calibration/prepared/sweep/cornell-heldout
      - data/calibration/prepared/sweep/jacquard

  # ---------------------------------------------------------------- the calibration report
  # Central training (image-wise, held-out objects, leave-one-category-out, single-category
  # transfer) and Table II's FedAvg, local Ensemble and A/A cells on the calibration draw, read
  # against published figures; the A/A spread and the seeds' power.
  calibration:
    wdir: ..
    cmd: python studies/stages/calibration.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/compute.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/augment.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/data/views.py
      - fogl/errors.py
      - fogl/experiments/__init__.py
      - fogl/experiments/cache.py
      - fogl/experiments/central.py
      - fogl/experiments/paper.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/experiments/transfer.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models/__init__.py
      - fogl/models/base.py
      - fogl/models/grconvnet.py
      - fogl/models/registry.py
      - fogl/models/regressors.py
      - fogl/reporting/__init__.py
      - fogl/reporting/claims.py
      - fogl/reporting/figures.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/reporting/paper_tables.csv
      - fogl/reporting/tables.py
      - fogl/studies/__init__.py
      - fogl/studies/budgets.py
      - fogl/studies/calibration.py
      - fogl/studies/common.py
      - fogl/studies/premise.py
      - studies/stages/calibration.py
      - results/validated.txt
      - data/calibration/prepared/study/cornell
      - data/calibration/prepared/study/cornell-heldout
      - reports/budget_candidates.json
    params:
      - study_budget
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute
      - calibration
    metrics:
      - reports/calibration.json:
          cache: false
    outs:
      - reports/calibration.md:
          cache: false
      - reports/figures/calibration_transfer.png:
          cache: false

  # ---------------------------------------------------------------- the budget
  # What the default round budget loses against 2x and 4x its rounds (Oracle, FedAvg IID and
  # r = 1.0), on the calibration draw; its default-budget FedAvg cells are the calibration's
  # (the cell cache runs them once).
  convergence:
    wdir: ..
    cmd: python studies/stages/convergence.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/compute.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/augment.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/data/views.py
      - fogl/errors.py
      - fogl/experiments/__init__.py
      - fogl/experiments/cache.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models/__init__.py
      - fogl/models/base.py
      - fogl/models/grconvnet.py
      - fogl/models/registry.py
      - fogl/models/regressors.py
      - fogl/reporting/__init__.py
      - fogl/reporting/figures.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/studies/__init__.py
      - fogl/studies/common.py
      - fogl/studies/convergence.py
      - studies/stages/convergence.py
      - results/validated.txt
      - data/calibration/prepared/study/cornell
      - data/calibration/prepared/study/cornell-heldout
    params:
      - study_budget
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute
      - calibration.generate_seed
      - calibration.seeds
    outs:
      - reports/convergence.md:
          cache: false
      - reports/convergence.json:
          cache: false
      - reports/figures/convergence.png:
          cache: false

  # Exp 5's regressors: Table VI's Oracle cell of AlexNet and ResNet-50 at the default
  # regressors' budget and two others, on the calibration draw.
  backbone_budget:
    wdir: ..
    cmd: python studies/stages/backbone_budget.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/compute.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/augment.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/data/views.py
      - fogl/errors.py
      - fogl/experiments/__init__.py
      - fogl/experiments/cache.py
      - fogl/experiments/paper.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models/__init__.py
      - fogl/models/base.py
      - fogl/models/grconvnet.py
      - fogl/models/registry.py
      - fogl/models/regressors.py
      - fogl/reporting/__init__.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/studies/__init__.py
      - fogl/studies/backbone_budget.py
      - fogl/studies/common.py
      - studies/stages/backbone_budget.py
      - results/validated.txt
      - data/calibration/prepared/sweep/cornell
      - data/calibration/prepared/sweep/cornell-heldout
    params:
      - sweep_budget
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute
      - calibration.generate_seed
      - calibration.seeds
    outs:
      - reports/backbone_budget.md:
          cache: false
      - reports/backbone_budget.json:
          cache: false

  # ---------------------------------------------------------------- a result: the premise
  # The paper's central question at the study budget, on the tables' benchmark (dvc.yaml's
  # prepare stage's output): FedAvg and FOGL-FedAvg over r, the pre-registered claims F1-F3.
  premise:
    wdir: ..
    cmd: python studies/stages/premise.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/compute.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/augment.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/data/views.py
      - fogl/errors.py
      - fogl/experiments/__init__.py
      - fogl/experiments/cache.py
      - fogl/experiments/paper.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models/__init__.py
      - fogl/models/base.py
      - fogl/models/grconvnet.py
      - fogl/models/registry.py
      - fogl/models/regressors.py
      - fogl/network.py
      - fogl/reporting/__init__.py
      - fogl/reporting/claims.py
      - fogl/reporting/figures.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/reporting/paper_tables.csv
      - fogl/reporting/tables.py
      - fogl/studies/__init__.py
      - fogl/studies/common.py
      - fogl/studies/premise.py
      - fogl/tracking.py
      - studies/stages/premise.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
    params:
      - study_budget
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute
      - tracking.mlflow
      - tracking.uri
    outs:
      - reports/premise.md:
          cache: false
      - reports/premise.json:
          cache: false
      - reports/figures/premise.png:
          cache: false

  # ---------------------------------------------------------------- a result: FOGL's mechanism
  # What FOGL's Step 1 and Step 2 did in Table II's FOGL-FedAvg cells. It reports a result, not
  # a calibration, so it runs on the tables' benchmark (dvc.yaml's prepare stage's output); its
  # cells at the default views are the premise study's (the dep on reports/premise.json orders
  # the two, so the cell cache runs them once).
  fogl_mechanism:
    wdir: ..
    cmd: python studies/stages/fogl_mechanism.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/compute.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/augment.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/data/views.py
      - fogl/errors.py
      - fogl/experiments/__init__.py
      - fogl/experiments/cache.py
      - fogl/experiments/paper.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models/__init__.py
      - fogl/models/base.py
      - fogl/models/grconvnet.py
      - fogl/models/registry.py
      - fogl/models/regressors.py
      - fogl/reporting/__init__.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/studies/__init__.py
      - fogl/studies/common.py
      - fogl/studies/fogl_mechanism.py
      - studies/stages/fogl_mechanism.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
      - reports/premise.json
    params:
      - study_budget
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute
    outs:
      - reports/fogl_mechanism.md:
          cache: false
      - reports/fogl_mechanism.json:
          cache: false
