"""FOGL: Federated Object Grasping Learning.

Sub-packages, by what a newcomer looks for:

- ``fogl.grasp``        rectangle geometry, GR-ConvNet map encoding/decoding, the Cornell metric
- ``fogl.data``         Cornell / Jacquard loaders, the synthetic benchmark, categories, partitions
- ``fogl.models``       GR-ConvNet, AlexNet and ResNet-50 regressors, the model registry
- ``fogl.federated``    robot side, server side, the simulated federation, the shared round loop
                        and the FL algorithms
- ``fogl.method``       FOGL itself: cross-evaluation, elimination, clustering, Step 1 / Step 2
- ``fogl.experiments``  what a table cell is, building and running one (``build_run``), the
                        paper's tables as cells, the process pool, the focus experiment
- ``fogl.reporting``    tables, claims, the FOGL summary and figures

Top-level modules: ``config`` (params.yaml, validated), ``errors``, ``io`` (atomic outputs),
``cli`` (stage-script helpers) and ``tracking`` (MLflow).
"""

__version__ = "0.1.0"
