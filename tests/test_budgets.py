"""The stated rules that choose the two budgets, on hand-made candidates (known answers)."""

import pytest

from fogl.studies import budgets
from fogl.studies.budgets import Candidate, choose_study, choose_sweep


def cand(name, role="study", oracle=90.0, iid=80.0, r1=60.0, fedavg=100.0, fogl=110.0, ora=200.0):
    return Candidate(
        name,
        role,
        (0, 1, 2),
        (oracle,) * 3,
        (iid,) * 3,
        (r1,) * 3,
        {"oracle": ora, "fedavg": fedavg, "fogl": fogl},
    )


def test_the_premise_minutes_count_its_cells():
    c = cand("a", fedavg=100.0, fogl=110.0, ora=200.0)
    # per seed 7 FedAvg + 5 FOGL + 1 Oracle = 700 + 550 + 200 = 1450 s; 5 seeds on 2 workers
    assert budgets.premise_minutes(c, 1.0) == pytest.approx(5 * 1450 / 2 / 60)
    assert budgets.premise_minutes(c, 1.5) == pytest.approx(1.5 * 5 * 1450 / 2 / 60)
    # the focus: 5 seeds side by side on 2 workers, 3 waves of FedAvg + FOGL
    assert budgets.focus_minutes(c, 1.0) == pytest.approx(3 * 210 / 60)


def test_the_study_rule_takes_the_drop_closest_to_the_papers_among_the_admissible():
    fast_small = cand("fast, drop 10", r1=70.0, fedavg=50.0, fogl=50.0, ora=100.0)
    large = cand("drop 20", r1=60.0)
    too_slow = cand("drop 30, too slow", r1=50.0, fedavg=400.0, fogl=400.0)
    unconverged = cand("drop 35, FedAvg 20 below", iid=70.0, r1=35.0)
    best, why = choose_study([fast_small, large, too_slow, unconverged], 1.0)
    assert best is large and "closest" in why
    # an overshoot counts by its distance: 47 is further from 37.81 than 30
    over = cand("drop 47", iid=85.0, r1=38.0)
    near = cand("drop 30", r1=50.0)
    assert choose_study([over, near], 1.0)[0] is near
    # a tie goes to the cheaper
    twin = cand("drop 20, cheaper", r1=60.0, fedavg=90.0)
    assert choose_study([large, twin], 1.0)[0] is twin


def test_with_none_admissible_the_study_rule_takes_fedavg_closest_to_its_oracle():
    a = cand("16 below", iid=74.0)
    b = cand("20 below", iid=70.0)
    best, why = choose_study([a, b, cand("slow", iid=89.0, fedavg=900.0)], 1.0)
    assert best is a and "none admissible" in why
    with pytest.raises(ValueError, match="time cap"):
        choose_study([cand("slow", fedavg=900.0)], 1.0)


def test_the_sweep_rule_takes_the_highest_fedavg_that_fits_the_hour():
    study = cand("study")
    timed = {"fedavg_seconds": 10.0, "seed_seconds": 4000.0}
    cheap = cand("cheap", "sweep", iid=20.0, fedavg=8.0)
    good = cand("good", "sweep", iid=40.0, fedavg=12.0)
    best_but_slow = cand("slow", "sweep", iid=50.0, fedavg=20.0)
    # tables: 4000 s x (fedavg / 10) over 2 workers; focus 3 waves of 210 s; data 3 min
    assert budgets.repro_minutes(study, good, timed, 1.0, 1) == pytest.approx(
        3.0 + 10.5 + 4000 * 1.2 / 2 / 60
    )
    best, _ = choose_sweep([cheap, good, best_but_slow], study, timed, 1.0, 1)
    assert best is good  # 53.5 min; the slow one 80.2
    # none fits: the shortest, said so
    slower = cand("slower", "sweep", iid=60.0, fedavg=25.0)
    best, why = choose_sweep([best_but_slow, slower], study, timed, 1.0, 1)
    assert best is best_but_slow and "none fits" in why


def test_the_study_seeds_are_as_many_as_the_time_cap_allows_and_at_least_five():
    slow = cand("slow", fedavg=130.0, fogl=140.0)  # 7 x 130 + 5 x 140 + 200 = 1810 s a seed
    assert budgets.seeds_for(slow, 1.0) == 5
    quick = cand("quick", fedavg=40.0, fogl=40.0, ora=60.0)  # 540 s a seed: 4.5 min on 2 workers
    assert budgets.seeds_for(quick, 1.0) == 16


def test_a_candidate_screened_without_a_fogl_cell_has_no_estimate_and_is_never_chosen():
    baselines_only = cand("baselines only", r1=45.0, fogl=None)
    study, sweep = cand("study"), cand("sweep", "sweep", fedavg=10.0)
    timed = {"fedavg_seconds": 10.0, "seed_seconds": 4000.0, "source": "x", "candidate": "sweep"}
    assert budgets.premise_minutes(baselines_only, 1.0) is None
    assert budgets.repro_minutes(baselines_only, sweep, timed, 1.0, 1) is None
    assert choose_study([baselines_only, study], 1.0)[0] is study
    as_dict = lambda c: {**vars(c), "seeds": list(c.seeds)}  # noqa: E731
    record = {
        "candidates": [as_dict(c) for c in (baselines_only, study, sweep)],
        "intel_per_here": 1.0,
        "timed_sweep": timed,
        "sweep_seeds": 1,
        "command": "c",
        "machine": "m",
        "factor_source": "f",
        "study": {"name": "study", "why": "w"},
        "sweep": {"name": "sweep", "why": "w"},
    }
    row = next(line for line in budgets.render(record) if "baselines only" in line)
    assert row.endswith("| - | - |")
