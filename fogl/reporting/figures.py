"""Figures: learning curves and cross-evaluation heatmaps (matplotlib, headless)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io import atomic_file  # noqa: E402


def save_figure(fig, path: str | Path) -> None:
    """Write ``fig`` as a PNG atomically and close it."""
    with atomic_file(path, "wb") as f:
        fig.savefig(f, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)


def learning_curves(
    curves: dict[str, Sequence[Sequence[dict]]], path: str | Path, title: str = ""
) -> None:
    """Test accuracy per round for several cells (``curves``: label -> one history per seed):
    the mean over the seeds, and its 95% interval as a band where there are several."""
    from .intervals import mean_ci

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for label, histories in curves.items():
        by_round: dict[int, list[float]] = {}
        for history in histories:
            for h in history:
                if h["accuracy"] is not None:
                    by_round.setdefault(h["round"] + 1, []).append(h["accuracy"])
        if not by_round:
            continue
        x = sorted(by_round)
        ivs = [mean_ci(by_round[k]) for k in x]
        (line,) = ax.plot(x, [iv.mean for iv in ivs], marker="o", markersize=3, label=label)
        if all(iv.n > 1 for iv in ivs):
            low, high = [iv.low for iv in ivs], [iv.high for iv in ivs]
            ax.fill_between(x, low, high, color=line.get_color(), alpha=0.15, linewidth=0)
    ax.set_xlabel("communication round")
    ax.set_ylabel("grasp accuracy on the test set (%)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    save_figure(fig, path)


def cross_evaluation_heatmap(
    matrix: Sequence[Sequence[float]],
    labels: Sequence[int],
    names: Sequence[str],
    path: str | Path,
    title: str = "",
) -> None:
    """``M`` (rows: whose model, columns: whose validation set) with robots ordered by cluster and
    cluster boundaries drawn; eliminated robots (label -1) last."""
    m = np.asarray(matrix, float)
    order = sorted(range(len(labels)), key=lambda k: (labels[k] < 0, labels[k], k))
    mo = m[np.ix_(order, order)]
    fig, ax = plt.subplots(figsize=(7, 6))
    im = ax.imshow(mo, vmin=0, vmax=100, cmap="viridis")
    ticks = [f"{names[k]} ({'x' if labels[k] < 0 else labels[k]})" for k in order]
    ax.set_xticks(range(len(order)), ticks, rotation=90, fontsize=7)
    ax.set_yticks(range(len(order)), ticks, fontsize=7)
    ax.set_xlabel("validation set of robot")
    ax.set_ylabel("model of robot")
    sorted_labels = [labels[k] for k in order]
    for b in range(1, len(order)):
        if sorted_labels[b] != sorted_labels[b - 1]:
            ax.axhline(b - 0.5, color="white", lw=1.5)
            ax.axvline(b - 0.5, color="white", lw=1.5)
    fig.colorbar(im, ax=ax, label="grasp accuracy (%)")
    if title:
        ax.set_title(title, fontsize=10)
    save_figure(fig, path)


def profile_heatmap(
    profile: Sequence[Sequence[float]],
    labels: Sequence[int],
    names: Sequence[str],
    path: str | Path,
    title: str = "",
) -> None:
    """FOGL-l's clustering features: each robot's model accuracy (%) on the server set's chunks,
    robots ordered by cluster (eliminated last)."""
    p = np.asarray(profile, float)
    order = sorted(range(len(labels)), key=lambda k: (labels[k] < 0, labels[k], k))
    fig, ax = plt.subplots(figsize=(5, 6))
    im = ax.imshow(p[order], vmin=0, vmax=100, cmap="viridis", aspect="auto")
    ax.set_yticks(
        range(len(order)),
        [f"{names[k]} ({'x' if labels[k] < 0 else labels[k]})" for k in order],
        fontsize=7,
    )
    ax.set_xlabel("chunk of the server's auxiliary set")
    ax.set_ylabel("model of robot")
    fig.colorbar(im, ax=ax, label="grasp accuracy (%)")
    if title:
        ax.set_title(title, fontsize=10)
    save_figure(fig, path)


def transfer_heatmap(matrix, names: Sequence[str], path: str | Path, title: str) -> None:
    """The transfer matrix: rows, the model trained on one category alone; columns, the test
    images of each category (accuracy %)."""
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    im = ax.imshow(np.asarray(matrix, float), vmin=0, vmax=100, cmap="viridis")
    ax.set_xticks(range(len(names)), names, rotation=90, fontsize=7)
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_xlabel("test images of category")
    ax.set_ylabel("model trained on category alone")
    ax.set_title(title, fontsize=9)
    fig.colorbar(im, ax=ax, label="grasp accuracy (%)")
    save_figure(fig, path)


def premise_figure(
    ours: dict, paper: dict, ratios: Sequence[float], path: str | Path, budget
) -> None:
    """Accuracy over the non-IID ratio r: FedAvg and FOGL-FedAvg (``ours``: name -> one
    ``{mean, half_width, n}`` per r, and ``"Oracle"``: one), the mean over the seeds with its 95%
    band, the Oracle as a line; the paper's two curves (``paper``: name -> one value per r)
    dashed beside them. ``budget``: what the runs trained at (its ``text()`` captions it)."""
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    colours = {"FedAvg": "tab:blue", "FOGL-Avg": "tab:orange"}
    x = np.asarray(ratios, dtype=float)
    for name, colour in colours.items():
        rows = ours[name]
        mean = np.array([np.nan if r["mean"] is None else r["mean"] for r in rows])
        hw = np.array([np.nan if r["half_width"] is None else r["half_width"] for r in rows])
        ax.plot(x, mean, marker="o", color=colour, label=f"{name}, ours")
        if np.all(np.isfinite(hw)):
            ax.fill_between(x, mean - hw, mean + hw, color=colour, alpha=0.18, linewidth=0)
        if name in paper:
            ax.plot(
                x,
                paper[name],
                "--",
                marker="s",
                markersize=3,
                color=colour,
                alpha=0.7,
                label=f"{name}, paper",
            )
    oracle = ours.get("Oracle")
    if oracle and oracle["mean"] is not None:
        ax.axhline(oracle["mean"], color="0.3", linestyle=":", label="Oracle, ours")
    ax.set_xlabel("non-IID ratio r (0 = IID, 1 = each robot holds one category)")
    ax.set_ylabel("grasp accuracy on the test set (%)")
    ax.set_xticks(x)
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    n = max(r["n"] for r in ours["FedAvg"])
    ax.set_title(f"{budget.text().split(', seeds')[0]}; {n} seeds, 95% bands", fontsize=9)
    save_figure(fig, path)
