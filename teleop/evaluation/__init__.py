"""Offline scores: the paper's Table II with baselines and per-subject ratios (evaluate.py, its
parser in evaluate_args.py, the fits in table_ii.py, the plots in plots.py), a model scored on
sessions the band was put on again for (cross_session.py), and the paper's variance check for
Method 3 (variance_check.py)."""
