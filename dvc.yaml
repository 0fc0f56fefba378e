stages:
  generate:
    cmd: python stages/generate.py
    deps:
      - stages/generate.py
      - fogl/data/synthetic.py
      - fogl/data/cornell.py
      - fogl/data/jacquard.py
      - fogl/data/images.py
      - fogl/data/cornell_objects.csv
      - fogl/viz.py
    params:
      - seed
      - generate
    outs:
      - data/raw/synthetic-cornell
      - data/raw/synthetic-jacquard
      - reports/figures/synthetic_contact_sheet.png:
          cache: false

  prepare:
    cmd: python stages/prepare.py
    deps:
      - stages/prepare.py
      - fogl/data/prepare.py
      - fogl/data/prepared.py
      - fogl/data/cornell.py
      - fogl/data/jacquard.py
      - fogl/data/images.py
      - fogl/data/categories.py
      - fogl/data/cornell_objects.csv
      - fogl/viz.py
      - ${data.cornell_dir}
      - ${data.jacquard_dir}
    params:
      - data
      - prepare
    outs:
      - data/prepared/cornell
      - data/prepared/jacquard
      - reports/figures/prepared_contact_sheet.png:
          cache: false
      - reports/recategorisation.md:
          cache: false

  partition:
    cmd: python stages/partition.py
    deps:
      - stages/partition.py
      - fogl/data/partition.py
      - data/prepared/cornell
    params:
      - seed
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
      - fogl/cells.py
      - fogl/config.py
      - fogl/experiment.py
      - fogl/focus.py
      - fogl/federated
      - fogl/method
      - fogl/models
      - fogl/grasp
      - fogl/data/augment.py
      - fogl/data/prepared.py
      - data/prepared/cornell
      - data/prepared/jacquard
      - data/shards
      - stages/focus_baseline.py
    params: &focus_params
      - seed
      - r
      - algorithm
      - variant
      - scenario
      - backbone
      - init
      - prepare.size_px
      - partition
      - model
      - train
      - fedprox
      - distill
      - server
      - fogl
      - pretrain
      - compute.torch_threads
    outs:
      - results/focus/baseline.json

  step1:
    cmd: python stages/step1.py
    deps:
      - fogl/cells.py
      - fogl/config.py
      - fogl/experiment.py
      - fogl/focus.py
      - fogl/federated
      - fogl/method
      - fogl/models
      - fogl/grasp
      - fogl/data/augment.py
      - fogl/data/prepared.py
      - data/prepared/cornell
      - data/prepared/jacquard
      - data/shards
      - stages/step1.py
    params: *focus_params
    outs:
      - results/focus/step1

  step2:
    cmd: python stages/step2.py
    deps:
      - fogl/focus.py
      - fogl/federated
      - fogl/method
      - fogl/models
      - data/prepared/cornell
      - data/prepared/jacquard
      - data/shards
      - results/focus/step1
      - stages/step2.py
    params: *focus_params
    outs:
      - results/focus/step2

  ensemble:
    cmd: python stages/ensemble.py
    deps:
      - fogl/focus.py
      - fogl/federated/evaluation.py
      - fogl/models
      - fogl/plots.py
      - data/prepared/cornell
      - data/shards
      - results/focus/baseline.json
      - results/focus/step1
      - results/focus/step2
      - stages/ensemble.py
    params: *focus_params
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
  # One stage per table (a column is too few cells to keep two workers busy); shared cells run once (fogl.tables.sweep_groups). The list is
  # checked against the library by tests/test_pipeline_files.py. MLflow logging code
  # (fogl/tracking.py) is deliberately not a dependency: it does not change any result.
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
        - fogl/cells.py
        - fogl/config.py
        - fogl/experiment.py
        - fogl/sweep.py
        - fogl/tables.py
        - fogl/federated
        - fogl/method
        - fogl/models
        - fogl/grasp
        - fogl/data/augment.py
        - fogl/data/partition.py
        - fogl/data/prepared.py
        - data/prepared/cornell
        - data/prepared/jacquard
        - stages/cells.py
      params:
        - seed
        - prepare.size_px
        - partition
        - model
        - train
        - fedprox
        - distill
        - server
        - fogl
        - pretrain
        - compute.torch_threads
        - tracking
      outs:
        - results/cells/${item}
        - results/models/${item}

  tables:
    cmd: python stages/tables.py
    deps:
      - fogl/tables.py
      - fogl/claims.py
      - fogl/paper_tables.csv
      - fogl/plots.py
      - fogl/method/fogl.py
      - stages/tables.py
      - results/cells/table2
      - results/cells/table3
      - results/cells/table4
      - results/cells/table5
      - results/cells/table6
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
