# Stage deps list exactly the fogl/ modules each stage script runs and params exactly the keys
# its read_params() reads; tests/test_pipeline_files.py checks both against the code.
stages:
  # every param checked before any stage deletes its outputs (every stage depends on it)
  validate:
    cmd: python stages/validate.py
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
      - fogl/experiments/focus.py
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
      - stages/validate.py
    params:
      - study_budget
      - sweep_budget
      - r
      - algorithm
      - scenario
      - backbone
      - init
      - variant
      - data
      - generate
      - calibration
      - prepare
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
      - tracking
    outs:
      - results/validated.txt

  generate:
    cmd: python stages/generate.py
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
      - stages/generate.py
      - results/validated.txt
    params:
      - generate
    outs:
      - data/raw/synthetic-cornell
      - data/raw/synthetic-jacquard

  prepare:
    cmd: python stages/prepare.py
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
      - stages/prepare.py
      - results/validated.txt
      - ${data.cornell_dir}
      - ${data.jacquard_dir}
    params:
      - data
      - prepare
      - study_budget.size_px
      - sweep_budget.size_px
    # kept in place while the stage runs (its atomic writes replace them only on success), so a
    # corrupt input file fails the stage without costing the previous prepared data
    outs:
      - data/prepared/study/cornell:
          persist: true
      - data/prepared/study/cornell-heldout:
          persist: true
      - data/prepared/study/jacquard:
          persist: true
      - data/prepared/sweep/cornell:
          persist: true
      - data/prepared/sweep/cornell-heldout:
          persist: true
      - data/prepared/sweep/jacquard:
          persist: true

  # the data's pictures and Table I count, redrawn from the cached data (never lost with it)
  synthetic_report:
    cmd: python stages/data_report.py synthetic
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
      - fogl/data/prepared.py
      - fogl/errors.py
      - fogl/grasp
      - fogl/io.py
      - fogl/reporting/__init__.py
      - fogl/reporting/overlays.py
      - stages/data_report.py
      - results/validated.txt
      - data/raw/synthetic-cornell
    outs:
      - reports/figures/synthetic_contact_sheet.png:
          cache: false

  data_report:
    cmd: python stages/data_report.py prepared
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
      - fogl/data/prepared.py
      - fogl/errors.py
      - fogl/grasp
      - fogl/io.py
      - fogl/reporting/__init__.py
      - fogl/reporting/overlays.py
      - stages/data_report.py
      - results/validated.txt
      - data/prepared/study/cornell
    outs:
      - reports/figures/prepared_contact_sheet.png:
          cache: false
      - reports/recategorisation.md:
          cache: false

  partition:
    cmd: python stages/partition.py
    deps:
      - fogl/__init__.py
      - fogl/cli.py
      - fogl/config.py
      - fogl/data/__init__.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/data/partition.py
      - fogl/data/prepared.py
      - fogl/errors.py
      - fogl/grasp
      - fogl/io.py
      - stages/partition.py
      - results/validated.txt
      - data/prepared/study/cornell
    params:
      - study_budget.seeds
      - r
      - partition
    outs:
      - data/shards

  # ---------------------------------------------------------------- the focus experiment
  # Driven by the top-level params (r, algorithm, variant, scenario, backbone, init):
  # `dvc exp run -S r=0.75` reruns partition and these four stages only.
  baseline:
    cmd: python stages/focus_baseline.py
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
      - fogl/experiments/focus.py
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
      - stages/focus_baseline.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
      - data/prepared/study/jacquard
      - data/shards
    params: &focus_params
      - study_budget
      - r
      - algorithm
      - variant
      - scenario
      - backbone
      - init
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute.workers
      - compute.torch_threads
      - compute.device
      - compute.deterministic
    outs:
      - results/focus/baseline

  step1:
    cmd: python stages/step1.py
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
      - fogl/experiments/focus.py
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
      - stages/step1.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
      - data/prepared/study/jacquard
      - data/shards
    params: *focus_params
    outs:
      - results/focus/step1

  step2:
    cmd: python stages/step2.py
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
      - fogl/experiments/focus.py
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
      - stages/step2.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
      - data/prepared/study/jacquard
      - data/shards
      - results/focus/step1
    params: *focus_params
    outs:
      - results/focus/step2

  ensemble:
    cmd: python stages/ensemble.py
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
      - fogl/experiments/focus.py
      - fogl/experiments/pool.py
      - fogl/experiments/run.py
      - fogl/experiments/settings.py
      - fogl/experiments/spec.py
      - fogl/federated
      - fogl/grasp
      - fogl/io.py
      - fogl/method
      - fogl/models
      - fogl/network.py
      - fogl/reporting/__init__.py
      - fogl/reporting/figures.py
      - fogl/reporting/intervals.py
      - fogl/tracking.py
      - stages/ensemble.py
      - results/validated.txt
      - data/prepared/study/cornell
      - data/prepared/study/cornell-heldout
      - data/prepared/study/jacquard
      - data/shards
      - results/focus/baseline
      - results/focus/step1
      - results/focus/step2
    params:
      - study_budget
      - r
      - algorithm
      - variant
      - scenario
      - backbone
      - init
      - partition
      - model
      - train
      - regressors
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute.torch_threads
      - compute.device
      - compute.deterministic
      - tracking.mlflow
      - tracking.uri
    metrics:
      - reports/metrics.json:
          cache: false
    plots:
      - reports/focus/curves.csv:
          cache: false
    outs:
      - reports/figures/focus_cross_evaluation.png:
          cache: false

  # ---------------------------------------------------------------- the table sweep
  # One stage per table (a column is too few cells to keep two workers busy); a cell two
  # tables share runs once, in the first (fogl.experiments.paper.sweep_groups).
  cells:
    foreach:
      - table2
      - table3
      - table4
      - table5
      - table6
    do:
      cmd: python stages/cells.py ${item}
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
        - fogl/experiments/cluster.py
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
        - fogl/reporting/figures.py
        - fogl/reporting/intervals.py
        - fogl/tracking.py
        - stages/cells.py
        - results/validated.txt
        - data/prepared/sweep/cornell
        - data/prepared/sweep/cornell-heldout
        - data/prepared/sweep/jacquard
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
        - tracking
      outs:
        - results/cells/${item}
        - results/models/${item}

  tables:
    cmd: python stages/tables.py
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
      - fogl/experiments/paper.py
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
      - fogl/reporting/claims.py
      - fogl/reporting/figures.py
      - fogl/reporting/intervals.py
      - fogl/reporting/measurement.py
      - fogl/reporting/paper_tables.csv
      - fogl/reporting/summary.py
      - fogl/reporting/tables.py
      - stages/tables.py
      - results/validated.txt
      - results/cells/table2
      - results/cells/table3
      - results/cells/table4
      - results/cells/table5
      - results/cells/table6
    params:
      - sweep_budget
      - model
      - regressors
    outs:
      - reports/tables:
          cache: false

plots:
  - reports/focus/curves.csv:
      x: round
      y: [base, fogl]
      title: "Focus run: test accuracy per round (%)"
      x_label: communication round
      y_label: grasp accuracy (%)
