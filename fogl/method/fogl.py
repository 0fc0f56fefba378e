"""FOGL and FOGL-l on top of any base algorithm (paper Section III, Fig. 2).

**Step 1** runs the base algorithm's rounds with a :class:`CrossEvaluation` hook. Every round:

1. (FOGL) the server sends the collected local models to every robot under fresh opaque tokens in
   a fresh random order; each robot scores every model on its validation set; the server maps the
   tokens back and builds ``M`` (``M[i, j]`` = accuracy % of robot i's model on robot j's set);
2. (with server data) the server scores each model on its auxiliary set, per chunk; models more
   than ``aux_margin`` points below the mean are eliminated too;
3. elimination by eq. (2): slot j aggregates its replacement i's model; models eliminated by the
   auxiliary rule alone are left out of that round's aggregation;
4. mean-shift clustering of the non-eliminated robots on their rows of ``M`` (plus their
   auxiliary profiles; FOGL-l: the profiles alone).

Step 1 ends when one clustering result (each eliminated robot's slot in its replacement's
cluster) has been seen more than ``gamma`` times, or after ``step1_max_rounds`` (then Step 2
drops the robots eliminated in most Step-1 rounds). **Step 2**: eliminated robots leave; each
cluster runs the base algorithm from the Step-1 global model for the remaining rounds (KD
algorithms distil toward their own cluster); clusters advance in lockstep so the ensemble can be
scored every round. The final model averages the cluster models' raw outputs (optionally weighted
by training images).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..federated.algorithms import Strategy
from ..federated.data import GraspData
from ..federated.environment import Environment, Schedule
from ..federated.evaluation import correct_from_outputs, ensemble_accuracy, many_outputs
from ..federated.loop import RoundHook, RoundRecord, federated_round, run_rounds
from ..federated.messages import EvaluationRequest, LocalUpdate, State, state_bytes
from ..federated.robot import Robot
from .clustering import canonical_labels, choose_bandwidth, mean_shift_labels
from .elimination import eliminate

# Bytes per reported accuracy (float32) in a robot's evaluation report.
ACCURACY_BYTES = 4
_STREAM_TOKENS, _STREAM_CHUNKS, _STREAM_JUDGE = 501, 502, 503
# a judged run scores each elimination's two models on this many test images (fixed, seeded): a
# Step-1 round judges up to all 20 local models, and the whole test set would cost more than the
# round's training
JUDGE_IMAGES = 256
ENSEMBLE_WEIGHTS = ("uniform", "size")
LIGHT_ELIMINATION = ("auxiliary", "none")  # FOGL-l: the auxiliary rule eliminates, or nothing does


@dataclass(frozen=True)
class FoglConfig:
    """FOGL's knobs (params.yaml section ``fogl``, which holds their defaults)."""

    beta: float  # elimination patience (percentage points), eq. (2)
    gamma: int  # Step 1 ends once one clustering result has been seen more than gamma times
    step1_max_rounds: int  # cap on Step 1 (must leave rounds for Step 2)
    bandwidth: float | None  # mean-shift bandwidth (percentage points); None = estimate
    bandwidth_quantile: float  # neighbour quantile of the estimated bandwidth
    bandwidth_noise_floor: float  # estimated bandwidth >= this x the features' noise distance
    views: int  # exact views (fogl.data.views) each validation image is scored under
    aux_margin: float  # eliminate models this many points below the mean auxiliary accuracy
    aux_chunks: int  # auxiliary profile: accuracy on this many fixed chunks of the auxiliary set
    aux_eval_images: int  # score models on this many (fixed, seeded) server images; 0 = all
    light_elimination: bool  # FOGL-l eliminates by the auxiliary rule (False: no elimination)
    ensemble: str  # uniform | size (weights = cluster training images)
    light: bool = False  # FOGL-l: no cross-evaluation, auxiliary profile only (set by the variant)
    # diagnosis only (a study sets it; the method never reads what it measures): score both
    # models of every Step-1 elimination on JUDGE_IMAGES test images (Step1Round.replacement_gain)
    judge_eliminations: bool = False


@dataclass
class Step1Round:
    """What the server learnt in one Step-1 round (kept in the run's record)."""

    round: int
    matrix: list | None  # M as nested lists (percent), None for FOGL-l
    aux_profile: list | None  # (N, chunks) percent, None without server data
    eliminated: dict  # robot -> replacement (eq. (2)); replacement -1 = auxiliary rule
    labels: list  # cluster label per robot, -1 = eliminated
    tokens: list = field(default_factory=list)  # the opaque tokens, in the order sent
    bandwidth: float = 0.0  # the mean-shift bandwidth this round's clustering used (points)
    slots: list = field(default_factory=list)  # cluster of each robot's slot (slot_labels)
    absent: list = field(default_factory=list)  # robots whose update or report did not arrive
    # judged runs only: per elimination with a replacement (in ``eliminated``'s order), the
    # replacement's model's accuracy minus the eliminated robot's on the judged test images
    replacement_gain: list = field(default_factory=list)


class StabilityRule:
    """Step 1's stopping rule (paper Sec. III-A): "if the same results are shown more than gamma
    times, Step 1 is finished". Read as written: Step 1 ends in the round in which one clustering
    result has been recorded for the (gamma + 1)-th time, counting every round so far, not only a
    run of consecutive rounds; or after ``max_rounds`` rounds (the cap). The result compared is
    the clustering list (:func:`slot_labels`), not the elimination list, which the paper keeps
    apart."""

    def __init__(self, gamma: int, max_rounds: int):
        if gamma < 1 or max_rounds < 1:
            raise ValueError(
                f"gamma and step1_max_rounds must be >= 1, got {gamma} and {max_rounds}"
            )
        self.gamma, self.max_rounds = gamma, max_rounds
        self.seen: list[tuple] = []
        self.skipped = 0  # rounds without a result (no robot reported: a deployment's faults)
        self.fired = False  # the rule (not the cap) ended Step 1

    def observe(self, labels) -> bool:
        """Record one round's (canonical) labels; True when Step 1 is over."""
        labels = tuple(labels)
        self.seen.append(labels)
        self.fired = self.seen.count(labels) > self.gamma
        return self.fired or len(self.seen) + self.skipped >= self.max_rounds

    def skip(self) -> bool:
        """A round without a result: it counts towards the cap, not towards the rule."""
        self.skipped += 1
        return len(self.seen) + self.skipped >= self.max_rounds


def judged_images(test: GraspData, seed: int) -> GraspData:
    """The test images a judged run scores eliminations on: :data:`JUDGE_IMAGES` of them, drawn
    once from the run's seed (all of them where there are fewer)."""
    if len(test) <= JUDGE_IMAGES:
        return test
    rng = np.random.default_rng(np.random.SeedSequence([seed, _STREAM_JUDGE]))
    return test.subset(np.sort(rng.choice(len(test), JUDGE_IMAGES, replace=False)))


def slot_labels(labels: Sequence[int], eliminated: dict[int, int]) -> tuple[int, ...]:
    """The clustering as a label per robot's slot: an eliminated robot's slot aggregates its
    replacement's model, so it takes the replacement's cluster (followed along a chain of
    replacements); -1 only where no clustered robot stands behind the slot (the auxiliary rule,
    or a cycle). Canonical, so that equal groupings compare equal."""
    out = []
    for j, label in enumerate(labels):
        seen = {j}
        while label < 0 and eliminated.get(j, -1) >= 0 and eliminated[j] not in seen:
            j = eliminated[j]
            seen.add(j)
            label = labels[j]
        out.append(label)
    return canonical_labels(out)


class CrossEvaluation(RoundHook):
    """FOGL's Step 1, as a hook of the shared round loop."""

    def __init__(self, cfg: FoglConfig, env: Environment):
        aux_eval = env.server_eval
        if cfg.light and aux_eval is None:
            raise ValueError("FOGL-l needs an auxiliary set on the server")
        self.cfg, self.model, self.robots, self.seed = (
            cfg,
            env.model,
            list(env.robots),
            env.server.seed,
        )
        self.aux_eval = aux_eval
        self.judge = judged_images(env.test, self.seed) if cfg.judge_eliminations else None
        self.fleet = env.fleet
        self.rounds: list[Step1Round] = []
        self.stability = StabilityRule(cfg.gamma, cfg.step1_max_rounds)
        self.validation_of = {r.id: r.n_validation for r in self.robots}
        self._finished = False
        self._comm, self._round = (0, 0), -1
        self._last: tuple = ()  # the last round's (robots, M, auxiliary profile)
        if aux_eval is not None:
            seq = np.random.SeedSequence([self.seed, _STREAM_CHUNKS])
            order = np.random.default_rng(seq).permutation(len(aux_eval))
            if 0 < cfg.aux_eval_images < len(order):
                order = order[: cfg.aux_eval_images]
            self.aux_eval = aux_eval = aux_eval.subset(np.sort(order))
            order = np.arange(len(aux_eval))
            chunks = np.array_split(order, min(cfg.aux_chunks, len(aux_eval)))
            self.chunks = [c for c in chunks if len(c)]

    # -- robots' side of the exchange, through plain messages ---------------------------------
    def cross_evaluate(
        self, round_idx: int, updates: Sequence[LocalUpdate]
    ) -> tuple[np.ndarray, list[str], list[int]]:
        """``M`` for this round's local models, the tokens, and the positions (in ``updates``) of
        the robots whose report arrived (their rows and columns of ``M`` are the filled ones).
        Each robot that sent an update sees only tokens, in a fresh order."""
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, _STREAM_TOKENS, round_idx]))
        order = rng.permutation(len(updates))
        tokens = [rng.bytes(8).hex() for _ in order]
        owner = {token: updates[k].robot for token, k in zip(tokens, order)}
        request = EvaluationRequest(
            {token: updates[k].state for token, k in zip(tokens, order)}, self.cfg.views
        )
        index = {u.robot: n for n, u in enumerate(updates)}
        asked = [r for r in self.robots if r.id in index]
        m = np.zeros((len(updates), len(updates)))
        reported = set()
        for report in self.fleet.evaluate(self.model, asked, request):
            reported.add(index[report.robot])
            for token, acc in report.accuracy.items():
                m[index[owner[token]], index[report.robot]] = acc
        n = len(updates)
        self._comm = (n * n * state_bytes(updates[0].state), n * n * ACCURACY_BYTES)
        return m, tokens, sorted(reported)

    def aux_profile(self, updates: Sequence[LocalUpdate]) -> tuple[np.ndarray, np.ndarray]:
        """Per-chunk auxiliary accuracy (N, chunks) and overall auxiliary accuracy (N,), percent."""
        profile, overall = [], []
        for outputs in many_outputs(self.model, [u.state for u in updates], self.aux_eval.inputs):
            ok = correct_from_outputs(self.model, outputs, self.aux_eval)
            profile.append([100.0 * ok[c].mean() for c in self.chunks])
            overall.append(100.0 * ok.mean())
        return np.array(profile), np.array(overall)

    def replacement_gains(
        self, updates: Sequence[LocalUpdate], eliminated: dict[int, int]
    ) -> list[float]:
        """Each elimination's replacement's accuracy minus the eliminated robot's model's on the
        judged test images (points), for the eliminations with a replacement, in
        ``eliminated``'s order; every model involved scored once."""
        pairs = [(j, i) for j, i in eliminated.items() if i >= 0]
        scored = sorted({k for pair in pairs for k in pair})
        outputs = many_outputs(self.model, [updates[k].state for k in scored], self.judge.inputs)
        acc = {
            k: 100.0 * float(correct_from_outputs(self.model, y, self.judge).mean())
            for k, y in zip(scored, outputs)
        }
        return [round(acc[i] - acc[j], 4) for j, i in pairs]

    # -- the hook -------------------------------------------------------------------------------
    def cluster(
        self, robots: Sequence[int], m: np.ndarray | None, profile: np.ndarray | None, keep
    ) -> tuple[np.ndarray, float]:
        """Mean-shift labels (-1 = left out) of the robots at positions ``keep``, on their rows of
        ``M`` and auxiliary profiles, and the bandwidth used."""
        cfg = self.cfg
        labels = np.full(len(robots), -1)
        if not len(keep):
            return labels, 0.0
        parts, sizes = [], []
        if m is not None:
            parts.append(m[keep])
            sizes += [self.validation_of[r] for r in robots]  # column j: robot j's set
        if profile is not None:
            parts.append(profile[keep])
            sizes += [len(c) for c in self.chunks]
        x = np.concatenate(parts, axis=1)
        bw = choose_bandwidth(
            x, sizes, cfg.bandwidth, cfg.bandwidth_quantile, cfg.bandwidth_noise_floor
        )
        labels[keep] = mean_shift_labels(x, bw)
        return labels, bw

    def over_all(self, robots: Sequence[int], values: Sequence[int]) -> list[int]:
        """``values`` of ``robots`` as one value per robot of the federation, -1 for the others
        (absent this round)."""
        at = dict(zip(robots, values))
        return [at.get(r.id, -1) for r in self.robots]

    def before_aggregate(self, round_idx, global_state, updates):
        cfg = self.cfg
        self._comm, self._round = (0, 0), round_idx
        m, tokens = None, []
        if not cfg.light:
            m, tokens, reported = self.cross_evaluate(round_idx, updates)
            if not reported:  # no robot could score: this round is the base algorithm's alone
                self._finished = self.stability.skip()
                return list(updates)
            if len(reported) < len(updates):  # no report: absent from M and from this round
                updates = [updates[k] for k in reported]
                m = m[np.ix_(reported, reported)]
        n = len(updates)
        eliminated: dict[int, int] = {} if m is None else eliminate(m, cfg.beta)
        profile = None
        if self.aux_eval is not None:
            profile, overall = self.aux_profile(updates)
            if not cfg.light or cfg.light_elimination:
                for j in np.flatnonzero(overall < overall.mean() - cfg.aux_margin):
                    eliminated.setdefault(int(j), -1)
        robots = [u.robot for u in updates]
        keep = [k for k in range(n) if k not in eliminated]
        labels, bw = self.cluster(robots, m, profile, keep)
        present = canonical_labels(labels)  # over this round's robots, as eliminated is
        labels = self.over_all(robots, present)
        slots = self.over_all(robots, slot_labels(present, eliminated))
        self._finished = self.stability.observe(slots)
        self._last = (robots, m, profile)
        gains = [] if self.judge is None else self.replacement_gains(updates, eliminated)
        self.rounds.append(
            Step1Round(
                round_idx,
                None if m is None else m.round(4).tolist(),
                None if profile is None else profile.round(4).tolist(),
                {robots[j]: (robots[i] if i >= 0 else -1) for j, i in eliminated.items()},
                labels,
                tokens,
                round(bw, 6),
                slots,
                [r.id for r in self.robots if r.id not in robots],
                gains,
            )
        )
        # slot j aggregates its replacement's model; auxiliary-only eliminations sit this round out
        out = []
        for k, u in enumerate(updates):
            i = eliminated.get(k)
            if i is None:
                out.append(u)
            elif i >= 0:
                r = updates[i]
                out.append(replace(u, state=r.state, n_steps=r.n_steps, normalizer=r.normalizer))
        return out or list(updates)

    def communication(self):
        return self._comm

    def round_extra(self):
        last = self.rounds[-1] if self.rounds else None
        if last is None or last.round != self._round:  # this round left no Step-1 record
            return {}
        return {
            "clusters": len({k for k in last.labels if k >= 0}),
            "eliminated": len(last.eliminated),
            "bandwidth": last.bandwidth,
        }

    def final_labels(self) -> tuple[list[int], bool]:
        """The clustering Step 2 uses, and whether the stopping rule (not the cap) ended Step 1.

        When the rule fired, the last round's lists (as the paper hands them over). When the cap
        ended Step 1, the robots eliminated (or absent) in most Step-1 rounds leave, and the
        others are clustered on the last round's cross-evaluation. A robot absent from the last
        round has no cluster: it sits Step 2 out, as an eliminated robot does."""
        if not self.rounds:  # no round had reports: nothing to cluster on, all stay together
            return [0] * len(self.robots), False
        if self.stability.fired:
            return self.rounds[-1].labels, True
        robots, m, profile = self._last
        out_count = np.sum([np.asarray(r.labels) < 0 for r in self.rounds], axis=0)
        position = {r.id: k for k, r in enumerate(self.robots)}
        keep = [k for k, r in enumerate(robots) if 2 * out_count[position[r]] <= len(self.rounds)]
        labels, _ = self.cluster(robots, m, profile, keep)
        return self.over_all(robots, canonical_labels(labels)), False

    @property
    def finished(self) -> bool:
        return self._finished


@dataclass
class Step1Outcome:
    """What Step 1 hands to Step 2 (the paper: the global model and the elimination and
    clustering lists)."""

    state: State  # the Step-1 global model
    history: list[RoundRecord]
    rounds: list[Step1Round]
    labels: list[int]  # the clustering Step 2 uses (-1 = eliminated)
    by_rule: bool  # False: the cap (or the budget) ended Step 1


@dataclass
class FoglResult:
    history: list[RoundRecord]
    step1_rounds: int
    step1_by_rule: bool  # the stopping rule, not the cap, ended Step 1
    step1: list[Step1Round]
    clusters: list[list[int]]  # robot ids per cluster (Step 2)
    eliminated: list[int]
    cluster_states: list[State]
    cluster_weights: list[float]
    global_state: State  # the Step-1 global model


def run_step1(
    strategy: Strategy,
    cfg: FoglConfig,
    env: Environment,
    start_state: State,
    schedule: Schedule,
    progress=None,
) -> Step1Outcome:
    """Step 1: the base algorithm's rounds with cross-evaluation, elimination and clustering,
    until the clustering is stable (or the cap, or the budget of ``schedule.rounds``)."""
    if cfg.ensemble not in ENSEMBLE_WEIGHTS:
        raise ValueError(f"fogl.ensemble must be one of {ENSEMBLE_WEIGHTS}, got {cfg.ensemble!r}")
    capped = replace(cfg, step1_max_rounds=min(cfg.step1_max_rounds, schedule.rounds))
    hook = CrossEvaluation(capped, env)
    res = run_rounds(strategy, env, start_state, schedule, hooks=[hook], progress=progress)
    labels, by_rule = hook.final_labels()
    return Step1Outcome(res.state, res.history, hook.rounds, labels, by_rule)


def step2_clusters(
    robots: Sequence[Robot], labels: Sequence[int]
) -> tuple[list[list[Robot]], list[int]]:
    """The clusters of non-eliminated robots (by label order) and the eliminated robots' ids.
    If every robot was eliminated (possible only through a domination cycle) they all stay, as
    one cluster."""
    groups: dict[int, list[Robot]] = {}
    for robot, label in zip(robots, labels):
        if label >= 0:
            groups.setdefault(label, []).append(robot)
    eliminated = sorted(r.id for r, label in zip(robots, labels) if label < 0)
    return [groups[label] for label in sorted(groups)] or [list(robots)], eliminated


def run_step2(
    strategy: Strategy,
    cfg: FoglConfig,
    env: Environment,
    step1: Step1Outcome,
    schedule: Schedule,
    progress=None,
) -> tuple[list[State], list[float], list[RoundRecord]]:
    """Step 2: each cluster runs the base algorithm from the Step-1 global model for the rest of
    the budget of ``schedule.rounds``, in lockstep; the history records the ensemble's accuracy."""
    clusters, _ = step2_clusters(env.robots, step1.labels)
    states = [step1.state for _ in clusters]
    weights = [
        float(sum(r.n_train for r in c)) if cfg.ensemble == "size" else 1.0 for c in clusters
    ]
    steps = range(len(step1.history), schedule.rounds)
    history = []
    for round_idx in progress(steps) if progress and len(steps) else steps:
        # all clusters' robots train side by side; each cluster aggregates on its own
        states, mean_loss, down, up, _ = federated_round(strategy, env, clusters, states, round_idx)
        evaluate = schedule.evaluates(round_idx)
        acc = ensemble_accuracy(env.model, states, env.test, weights) if evaluate else None
        history.append(
            RoundRecord(round_idx, acc, mean_loss, down, up, {"clusters": len(clusters)})
        )
    return states, weights, history


def run_fogl(
    strategy: Strategy,
    cfg: FoglConfig,
    env: Environment,
    start_state: State,
    schedule: Schedule,
    progress=None,
) -> FoglResult:
    """FOGL-X (or FOGL-X-l with ``cfg.light``) for a budget of ``schedule.rounds`` rounds."""
    step1 = run_step1(strategy, cfg, env, start_state, schedule, progress)
    states, weights, history = run_step2(strategy, cfg, env, step1, schedule, progress)
    clusters, eliminated = step2_clusters(env.robots, step1.labels)
    return FoglResult(
        step1.history + history,
        len(step1.history),
        step1.by_rule,
        step1.rounds,
        [[r.id for r in c] for c in clusters],
        eliminated,
        states,
        weights,
        step1.state,
    )


def cluster_agreement(
    clusters: Sequence[Sequence[int]], dominant_categories: Sequence[str]
) -> dict:
    """Adjusted Rand index of the Step-2 clusters (non-eliminated robots) against the robots'
    dominant categories and against home/office. 1 = the same grouping, about 0 = chance.
    ``dominant_categories[k]`` is robot k's category."""
    from sklearn.metrics import adjusted_rand_score

    from ..data.categories import LARGE_OF

    robots = [r for c in clusters for r in c]
    found = [i for i, c in enumerate(clusters) for _ in c]
    category = [dominant_categories[r] for r in robots]
    large = [LARGE_OF.get(c, c) for c in category]
    if len(robots) < 2:
        return {"ari_category": float("nan"), "ari_home_office": float("nan")}
    return {
        "ari_category": float(adjusted_rand_score(category, found)),
        "ari_home_office": float(adjusted_rand_score(large, found)),
    }
