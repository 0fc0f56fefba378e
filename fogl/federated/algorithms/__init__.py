"""Federated algorithms as small strategy objects; each overrides one hook of :class:`Strategy`."""

from .base import Strategy
from .fedavg import FedAvg
from .feddf import FedDF
from .feddistill import FedDistill
from .fednova import FedNova
from .fedprox import FedProx

ALGORITHMS = {
    "fedavg": FedAvg,
    "fedprox": FedProx,
    "fednova": FedNova,
    "feddistill": FedDistill,
    "feddf": FedDF,
}
# Algorithms that need data on the server.
KNOWLEDGE_BASED = ("feddistill", "feddf")


def make_strategy(name: str, prox_mu: float = 0.0) -> Strategy:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(ALGORITHMS)}")
    return FedProx(prox_mu) if name == "fedprox" else ALGORITHMS[name]()


__all__ = [
    "ALGORITHMS",
    "KNOWLEDGE_BASED",
    "FedAvg",
    "FedDF",
    "FedDistill",
    "FedNova",
    "FedProx",
    "Strategy",
    "make_strategy",
]
