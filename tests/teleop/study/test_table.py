"""Table III from trials: mean +- SE across operators, the time limit counted for failures,
ratios to Method 1, the paper beside; the per-object chart and the CSV."""

import csv
import json

import pytest

from teleop.study.chart import write_chart
from teleop.study.plan import plan
from teleop.study.table import (
    mean_se,
    ordering,
    render,
    small_objects,
    table,
    write_csv,
    write_json,
)


def trial(op, method, obj, time_s, tries, success=True):
    return {"operator": op, "method": method, "order": 0, "trial": 0, "object": obj,
            "task": "cross_line", "success": success, "time_s": time_s, "tries": tries}  # fmt: skip


TRIALS = [
    trial(0, "hybrid", "can", 20.0, 1),
    trial(0, "hybrid", "marble", 40.0, 1),
    trial(1, "hybrid", "can", 30.0, 1),
    trial(1, "hybrid", "marble", 50.0, 2),
    trial(0, "pca", "can", 30.0, 1),
    trial(0, "pca", "marble", 240.0, 3, success=False),
    trial(1, "pca", "can", 40.0, 2),
    trial(1, "pca", "marble", 240.0, 0, success=False),
]


def test_mean_and_standard_error():
    assert mean_se([1.0, 3.0]) == (2.0, 1.0)
    assert mean_se([5.0]) == (5.0, 0.0)


def test_rows_are_means_over_operators_with_failures_at_the_time_limit():
    hybrid, pca = table(TRIALS)
    assert hybrid.method == "hybrid" and hybrid.operators == 2 and hybrid.objects == 2
    assert hybrid.time_s == pytest.approx((35.0, 5.0))  # operators: 30 and 40
    assert hybrid.tries == pytest.approx((1.25, 0.25))
    assert hybrid.successes == (2.0, 0.0)
    assert pca.time_s == pytest.approx((137.5, 2.5))  # 135 and 140
    assert pca.successes == (1.0, 0.0)
    assert pca.ratio_to_hybrid == pytest.approx(137.5 / 35.0)
    assert pca.small_ratio_to_hybrid == pytest.approx(240.0 / 45.0)  # the marble only


def test_the_paper_is_printed_beside_and_the_ordering_reported():
    rows = table(TRIALS)
    text = render(rows)
    assert "37.6 +- 3.8" in text and "63.9 +- 9.1" in text and "1.70x" in text
    assert "35.0 +- 5.0" in text and "3.93x" in text
    assert ordering(rows) == "fastest to slowest here: hybrid < pca; in the paper: hybrid < pca"
    assert small_objects(rows) == "small objects, time / Method 1: pca 5.33x (paper 3.43x)"


def test_files(tmp_path):
    write_csv(TRIALS, tmp_path / "t.csv")
    rows = list(csv.DictReader((tmp_path / "t.csv").open()))
    assert len(rows) == 8 and rows[5]["success"] == "False" and rows[5]["time_s"] == "240.0"
    write_json(table(TRIALS), tmp_path / "t.json", {"run": {"operators": [0, 1]}})
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["methods"][0]["time_s"] == [35.0, 5.0] and doc["paper"]["hybrid"]
    write_chart(TRIALS, tmp_path / "c.png", 240.0)
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_each_operator_uses_each_method_once_in_a_shuffled_order():
    methods = ["hybrid", "pca", "pose_force", "glove"]
    sessions = plan([0, 1, 2, 3, 4], methods, seed=0)
    assert len(sessions) == 20 and plan([0, 1, 2, 3, 4], methods, seed=0) == sessions
    orders = set()
    for op in range(5):
        mine = [s for s in sessions if s.operator == op]
        assert sorted(s.method for s in mine) == sorted(methods)
        assert [s.order for s in mine] == [0, 1, 2, 3]
        orders.add(tuple(s.method for s in mine))
    assert len(orders) > 1
