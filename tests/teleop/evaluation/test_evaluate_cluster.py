"""`teleop evaluate --subjects --cluster`: each subject a task of a real Dask cluster (a scheduler
and two workers, processes of their own on 127.0.0.1), the same tables as in this process."""

import json

from tests.conftest import teleop


def test_subjects_evaluated_on_a_cluster_give_the_local_tables(tmp_path, dask_cluster):
    import subprocess

    from fakes.db1_file import db1_like

    address, _ = dask_cluster
    for k in (1, 2):
        (tmp_path / f"S{k}").mkdir()
        db1_like(tmp_path / f"S{k}" / f"S{k}_A1_E1.mat", seed=k)
    tables = {}
    for where in ((), ("--cluster", address)):
        out = tmp_path / f"t{len(where)}.json"
        run = subprocess.run(
            teleop("evaluate", "--subjects", str(tmp_path / "S1"), str(tmp_path / "S2"),
                   "--train-reps", "1,2,3,4", "--test-reps", "5,6", "--json", str(out),
                   "--set", "krr_max_samples=600", "--set", "krr_cv_samples=300", *where),
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        tables[where] = json.loads(out.read_text())
    local, spread = tables[()], tables[("--cluster", address)]
    assert "on the Dask cluster at" in run.stdout and "evaluated S2" in run.stdout
    assert spread["n_subjects"] == 2
    for name in ("S1", "S2"):
        assert spread["subjects"][name]["regression"] == local["subjects"][name]["regression"]
    assert spread["regression"] == local["regression"]  # pooled over the subjects alike
