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
