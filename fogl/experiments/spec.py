"""What to run and what comes back: :class:`CellSpec` names one simulated run (a method at a
non-IID ratio, with a server scenario, a backbone and an initial model); :class:`CellResult`
holds its accuracy, curve, traffic and FOGL record."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from numbers import Integral

from ..federated.algorithms import ALGORITHMS, KNOWLEDGE_BASED
from ..method.fogl import cluster_agreement

METHODS = ("oracle", "ensemble", *ALGORITHMS)  # the baselines, then every registered algorithm
VARIANTS = ("none", "fogl", "fogl-l")
INITS = ("scratch", "cornell", "jacquard")


@dataclass(frozen=True)
class CellSpec:
    """What to run. ``r = 0`` is IID. ``scenario``: data on the server (none | cornell | jacquard).
    ``init``: scratch, or pretrained on the server's Cornell ``others`` / Jacquard set. ``seed``
    deals the partition and draws the initial model and every training step; a table entry is
    the cell (:attr:`label`) over the seeds.

    ``replica``: the robots' training stream (their batch orders, augmentation draws and dropout
    masks) redrawn, everything else of the seed's run kept: the partition, the start model and
    every other stream (the server's distillation draws, FOGL's tokens). Replica 0 is the run
    itself; replica k > 0 is the same run with a different draw of the robots' training noise,
    so two replicas differ only by that noise. The oracle trains centrally on a stream of its
    own, not the robots', so it has replica 0 only."""

    method: str
    r: float
    variant: str = "none"
    scenario: str = "none"
    backbone: str = "grconvnet"
    init: str = "scratch"
    seed: int = 0
    replica: int = 0

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; known: {METHODS}")
        if self.variant not in VARIANTS:
            raise ValueError(f"unknown variant {self.variant!r}; known: {VARIANTS}")
        if self.init not in INITS:
            raise ValueError(f"unknown init {self.init!r}; known: {INITS}")
        if self.variant != "none" and self.method in ("oracle", "ensemble"):
            raise ValueError("FOGL runs on a federated base algorithm, not on oracle/ensemble")
        if isinstance(self.replica, bool) or not isinstance(self.replica, Integral):
            raise ValueError(f"replica must be an integer >= 0, not {self.replica!r}")
        if self.replica < 0:
            raise ValueError(f"replica must be an integer >= 0, not {self.replica!r}")
        object.__setattr__(self, "replica", int(self.replica))  # a plain int (JSON, labels)
        if self.replica and self.method == "oracle":
            raise ValueError(
                "the oracle trains centrally on a stream of its own, not on the robots' training "
                f"streams: it has replica 0 only (not {self.replica})"
            )
        needs_server_data = (
            self.method in KNOWLEDGE_BASED or self.variant == "fogl-l" or self.init != "scratch"
        )
        if needs_server_data and self.scenario == "none":
            raise ValueError(
                f"{self.label} needs data on the server (scenario cornell or jacquard)"
            )

    @property
    def label(self) -> str:
        r = "IID" if self.r == 0 else f"r={self.r:g}"
        variant = "" if self.variant == "none" else f"{self.variant}-"
        label = f"{variant}{self.method}|{r}|server={self.scenario}|{self.backbone}"
        label += f"|init={self.init}"
        return f"{label}|replica={self.replica}" if self.replica else label

    @property
    def run_label(self) -> str:
        """The cell and its seed: one run."""
        return f"{self.label}|seed={self.seed}"

    @property
    def key(self) -> str:
        """A file-name-safe identifier of the run."""
        return self.run_label.replace("|", "__").replace("=", "-").replace("&", "and")


@dataclass
class CellResult:
    spec: CellSpec
    accuracy: float  # final grasp accuracy (%) on the test set
    history: list[dict]  # one RoundRecord (as a dict) per round
    seconds: float
    bytes_down: int
    bytes_up: int
    fogl: dict | None = None  # FOGL's record (see fogl_record): Step 1, clusters, eliminations
    states: list = field(default_factory=list, repr=False)  # final model(s): one, or an ensemble's
    model_files: list = field(default_factory=list)  # where the pool saved them
    models_note: str = ""
    n_test: int = 0  # test images the accuracy is measured on
    start_accuracy: float | None = None  # the start model's (before round 1), same test set

    @property
    def trained(self) -> bool:
        """Whether the run learnt anything: its final accuracy is above its start model's."""
        return self.start_accuracy is None or self.accuracy > self.start_accuracy

    @classmethod
    def from_history(cls, spec, accuracy, history, seconds=0.0, fogl=None, states=()) -> CellResult:
        """A result whose traffic is the sum over ``history``'s rounds."""
        down = int(sum(h["bytes_down"] for h in history))
        up = int(sum(h["bytes_up"] for h in history))
        return cls(spec, float(accuracy), history, seconds, down, up, fogl, list(states))

    def summary(self) -> dict:
        """The cell's outcome: a pure function of its spec, settings, data and code (the wall
        time, which is not, is :attr:`seconds` only). ``replica`` is a key only of a replica
        (k > 0): the run itself (replica 0) has no such key."""
        spec = asdict(self.spec)
        if not spec["replica"]:
            del spec["replica"]
        out = {
            "cell": self.spec.label,
            **spec,
            "accuracy": round(self.accuracy, 2),
            "n_test": self.n_test,
            "start_accuracy": None
            if self.start_accuracy is None
            else round(self.start_accuracy, 2),
            "trained": self.trained,
            "bytes_down": self.bytes_down,
            "bytes_up": self.bytes_up,
        }
        if self.fogl:
            out.update({k: self.fogl[k] for k in ("step1_rounds", "clusters", "eliminated")})
            ari = cluster_agreement(self.fogl["clusters"], self.fogl["dominant_categories"])
            out.update({k: round(v, 3) for k, v in ari.items()})
        return out


def state_megabytes(states) -> float:
    return sum(t.numel() * t.element_size() for s in states for t in s.values()) / 1e6
