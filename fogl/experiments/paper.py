"""The paper's five experiments as Tables II-VI: their rows and columns, the cell each entry
needs, and the grouping of the cells into one sweep stage per table.

Cells are *canonical*: a run that does not use data on the server (Oracle, Ensemble, FedAvg,
FedProx and FedNova from scratch) has ``scenario = "none"`` whichever table lists it, so the
FedAvg/FedProx/FedNova rows of Tables II-IV, the scratch columns of Table V and the GR-ConvNet
column of Table VI are computed once and shared, as the paper's identical numbers are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .spec import CellSpec

RATIOS = ((0.0, "IID"), (0.25, "r=0.25"), (0.5, "r=0.5"), (0.75, "r=0.75"), (1.0, "r=1.0"))
EXTREMES = ((0.0, "IID"), (1.0, "r=1.0"))
AVERAGE_BASED = ("fedavg", "fedprox", "fednova")
ROW_METHODS = {
    "Oracle": ("oracle", "none"),
    "Ensemble": ("ensemble", "none"),
    "FedAvg": ("fedavg", "none"),
    "FedProx": ("fedprox", "none"),
    "FedNova": ("fednova", "none"),
    "FedDistill": ("feddistill", "none"),
    "FedDfusion": ("feddf", "none"),
}
_FOGL_BASES = {
    "Avg": "fedavg",
    "Prox": "fedprox",
    "Nova": "fednova",
    "Distill": "feddistill",
    "Dfusion": "feddf",
}
for _short, _method in _FOGL_BASES.items():
    ROW_METHODS[f"FOGL-{_short}"] = (_method, "fogl")
    ROW_METHODS[f"FOGL-{_short}-l"] = (_method, "fogl-l")


@dataclass(frozen=True)
class Column:
    name: str  # as in the CSV header: "IID", "r=0.25", "cornell/IID", ...
    r: float
    scenario: str
    backbone: str = "grconvnet"
    init: str = "scratch"


@dataclass(frozen=True)
class Table:
    number: int
    title: str
    rows: tuple[str, ...]
    columns: tuple[Column, ...]
    missing: frozenset  # (row, column name) pairs that are "-" in the paper


def _ratio_columns(scenario: str) -> tuple[Column, ...]:
    return tuple(Column(name, r, scenario) for r, name in RATIOS)


_KD_ROWS = (
    ("FedAvg", "FedProx", "FedNova", "FedDistill", "FedDfusion")
    + tuple(f"FOGL-{s}-l" for s in _FOGL_BASES)
    + tuple(f"FOGL-{s}" for s in _FOGL_BASES)
)
_NEEDS_SERVER = ("FedDfusion", "FOGL-Avg-l", "FOGL-Nova-l", "FOGL-Dfusion-l", "FOGL-Dfusion")

TABLES: tuple[Table, ...] = (
    Table(
        2,
        "Exp 1: no data on the server",
        (
            "Oracle",
            "Ensemble",
            "FedAvg",
            "FedProx",
            "FedNova",
            "FOGL-Avg",
            "FOGL-Prox",
            "FOGL-Nova",
        ),
        _ratio_columns("none"),
        frozenset(("Oracle", name) for _, name in RATIOS[1:]),
    ),
    Table(
        3,
        "Exp 2: the Cornell 'others' set on the server",
        _KD_ROWS,
        _ratio_columns("cornell"),
        frozenset(),
    ),
    Table(
        4,
        "Exp 3: the Jacquard set on the server",
        _KD_ROWS,
        _ratio_columns("jacquard"),
        frozenset(),
    ),
    Table(
        5,
        "Exp 4: initial models (scratch, Cornell-pretrained, Jacquard-pretrained)",
        (
            "FedAvg",
            "FedNova",
            "FedDfusion",
            "FOGL-Avg-l",
            "FOGL-Nova-l",
            "FOGL-Dfusion-l",
            "FOGL-Avg",
            "FOGL-Nova",
            "FOGL-Dfusion",
        ),
        tuple(Column(f"scratch/{n}", r, "none") for r, n in EXTREMES)
        + tuple(
            Column(f"{s}/{n}", r, s, init=s) for s in ("cornell", "jacquard") for r, n in EXTREMES
        ),
        frozenset((row, f"scratch/{n}") for row in _NEEDS_SERVER for _, n in EXTREMES),
    ),
    Table(
        6,
        "Exp 5: backbones, with the Cornell 'others' set on the server",
        (
            "Oracle",
            "FedAvg",
            "FedNova",
            "FedDfusion",
            "FOGL-Avg-l",
            "FOGL-Nova-l",
            "FOGL-Dfusion-l",
            "FOGL-Avg",
            "FOGL-Nova",
            "FOGL-Dfusion",
        ),
        tuple(
            Column(f"{b}/{n}", r, "cornell", backbone=b)
            for b in ("alexnet", "resnet50", "grconvnet")
            for r, n in EXTREMES
        ),
        frozenset(("Oracle", f"{b}/r=1.0") for b in ("alexnet", "resnet50", "grconvnet")),
    ),
)


AA_ROW = "FedAvg (replica 1)"
AA_CELLS: dict[str, CellSpec] = {
    "IID": CellSpec("fedavg", 0.0, replica=1),
    "r=1.0": CellSpec("fedavg", 1.0, replica=1),
}
"""The A/A check: Table II column name -> the same FedAvg run as that column's FedAvg cell (the
same partition and start model) with only the robots' training stream redrawn (replica 1), so
its true difference from the FedAvg cell is zero and the spread of the measured differences is
the training noise alone. Seed 0 here; :func:`sweep_groups` runs each once per seed with Table
II's cells."""


def canonical(spec: CellSpec) -> CellSpec:
    """The same run whichever table asks: server data only where the run uses it."""
    uses_server = (
        spec.method not in ("oracle", "ensemble", *AVERAGE_BASED)
        or spec.variant != "none"
        or spec.init != "scratch"
    )
    return spec if uses_server else replace(spec, scenario="none")


def cell_for(table: Table, row: str, column: Column) -> CellSpec | None:
    """The cell behind one table entry (None where the paper has "-")."""
    if (row, column.name) in table.missing:
        return None
    method, variant = ROW_METHODS[row]
    return canonical(
        CellSpec(method, column.r, variant, column.scenario, column.backbone, column.init)
    )


def sweep_groups(seeds: tuple[int, ...] = (0,)) -> dict[str, list[CellSpec]]:
    """Unique cells, each once per seed, grouped by the first table that lists them (one DVC
    stage each, ``table<n>``); a table whose cells all appear earlier gets no group. Table II's
    group also runs the A/A cells (:data:`AA_CELLS`), after the table's own.

    One stage per table rather than per column: a column has 7-12 cells, so a two-worker pool
    idles on the last cell of every column; a table keeps both workers busy."""
    seen: set[CellSpec] = set()
    groups: dict[str, list[CellSpec]] = {}
    for table in TABLES:
        cells = []
        for column in table.columns:
            for row in table.rows:
                spec = cell_for(table, row, column)
                if spec is not None and spec not in seen:
                    seen.add(spec)
                    cells.append(spec)
        if table.number == 2:
            cells.extend(AA_CELLS.values())  # no table lists a replica, so none was seen
        if cells:
            groups[group_name(table)] = [replace(c, seed=s) for s in seeds for c in cells]
    return groups


def group_name(table: Table) -> str:
    return f"table{table.number}"
