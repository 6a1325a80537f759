"""Reading other people's recordings: CSV layouts and column checks, NinaPro databases by their
conventions, --classes and --channels on every format."""

import shutil
import subprocess
import sys

import numpy as np
import pytest
import scipy.io

from common.csv_recordings import CsvFormat
from common.ninapro import DATABASES
from common.recording import RecordingError
from common.recording_files import ReadOptions, load_recording, read_recording
from tests.conftest import teleop


def test_libemg_names_with_and_without_the_emg_suffix(libemg_dir, tmp_path):
    plain = tmp_path / "plain"
    plain.mkdir()
    for f in libemg_dir.glob("R_*_EMG.csv"):
        shutil.copy(f, plain / f.name.replace("_EMG", ""))
    a, b = load_recording(libemg_dir), load_recording(plain)
    assert a.emg.shape == b.emg.shape == (len(a.emg), 8) and np.array_equal(a.emg, b.emg)
    assert a.label_names == b.label_names and a.sample_type == "int8" and a.units == "counts"
    assert len(a.segments()) == 20  # one continuous stretch per file


def test_wrong_and_mixed_column_counts_name_the_file(libemg_dir, tmp_path):
    seven = tmp_path / "seven.csv"
    np.savetxt(seven, np.zeros((50, 7)), fmt="%d", delimiter=",")
    with pytest.raises(RecordingError, match=r"seven.csv: 7 columns per row, expected 8"):
        load_recording(seven)
    rec = load_recording(seven, ReadOptions(csv=CsvFormat(columns=7)))
    assert rec.emg.shape == (50, 7)
    assert load_recording(seven, ReadOptions(csv=CsvFormat(columns=None))).emg.shape == (50, 7)
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    shutil.copy(libemg_dir / "R_0_C_0_EMG.csv", mixed)
    np.savetxt(mixed / "R_0_C_1_EMG.csv", np.zeros((50, 7)), fmt="%d", delimiter=",")
    with pytest.raises(
        RecordingError, match=r"differ in their number of columns \(7 columns: R_0_C_1"
    ):
        load_recording(mixed)
    ragged = tmp_path / "ragged.csv"
    ragged.write_text("1,2,3,4,5,6,7,8\n1,2,3\n")
    with pytest.raises(RecordingError, match="ragged.csv: not a CSV of numbers"):
        load_recording(ragged)
    other = tmp_path / "other"
    other.mkdir()
    (other / "open_1.csv").write_text("1,2\n")
    named = r"no files named R_<rep>_C_<class>_EMG.csv, .*D<day>M<class>T<rep>.csv .*open_1"
    with pytest.raises(RecordingError, match=named):
        load_recording(other)
    res = subprocess.run(
        teleop("run", "emg_source", "--source", "replay", "--file", str(seven)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "7 columns per row, expected 8" in res.stderr


def test_float_csv_of_another_amplifier_with_a_header(tmp_path):
    path = tmp_path / "trigno.csv"
    rng = np.random.default_rng(0)
    data = rng.normal(0, 2e-5, (400, 16))
    np.savetxt(path, data, delimiter=",", header=",".join(f"ch{i}" for i in range(16)))
    fmt = CsvFormat(rate_hz=2000.0, columns=16, float_units="V")
    rec = load_recording(path, ReadOptions(csv=fmt))
    assert rec.sample_type == "float64" and rec.units == "V" and rec.rate_hz == 2000.0
    np.testing.assert_allclose(rec.emg, data, rtol=1e-12)


def ninapro_file(path, emg, stimulus, repetition, glove=None):
    fields = {"emg": emg, "restimulus": stimulus[:, None], "rerepetition": repetition[:, None]}
    if glove is not None:
        fields["glove"] = glove
    scipy.io.savemat(path, fields)
    return path


def real_db5_like(libemg_dir, tmp_path):
    """A DB5-shaped file from real Myo data: two bands (the second turned by one electrode),
    rest (0), open (5) and close (6), three repetitions, a 22-sensor raw glove."""
    parts, stim, reps = [], [], []
    for rep in (0, 1, 2):
        for cls, number in ((2, 0), (1, 5), (2, 0), (0, 6)):
            emg = np.loadtxt(libemg_dir / f"R_{rep}_C_{cls}_EMG.csv", delimiter=",")
            parts.append(np.hstack([emg, np.roll(emg, 1, axis=1)]))
            stim.append(np.full(len(emg), number))
            reps.append(np.full(len(emg), 0 if number == 0 else rep + 1))
    emg = np.concatenate(parts)
    raw_glove = np.random.default_rng(1).uniform(40, 200, (len(emg), 22))
    path = tmp_path / "S1_E2_A1.mat"
    return ninapro_file(path, emg, np.concatenate(stim), np.concatenate(reps), raw_glove)


def test_db5_is_two_myos_at_200_hz_and_selectable(libemg_dir, tmp_path):
    path = real_db5_like(libemg_dir, tmp_path)
    rec = load_recording(path)
    assert rec.meta["database"] == 5 and rec.rate_hz == 200.0 and rec.sample_type == "int8"
    assert rec.emg.shape[1] == 16 and rec.label_names == ("rest", "stimulus_5", "stimulus_6")
    assert set(rec.meta["repetitions"]) == {1, 2, 3}  # rest joins the repetition before it
    assert rec.glove_layout == "human_cyberglove22" and np.all(np.isfinite(rec.glove_rad))
    assert any("raw CyberGlove readings" in n for n in rec.meta["notices"])
    second = read_recording(path, ReadOptions(channels="myo2", classes="rest=0,spread=5"))
    assert second.emg.shape[1] == 8 and np.array_equal(second.emg, rec.emg[:, 8:])
    assert second.label_names == ("normal", "spread")
    assert (second.labels == -1).sum() == (rec.labels == 2).sum()  # stimulus 6 left out
    assert read_recording(path, ReadOptions(channels="0-3,12")).emg.shape[1] == 5
    with pytest.raises(RecordingError, match="channels 0-15 only"):
        read_recording(path, ReadOptions(channels="0-16"))
    with pytest.raises(RecordingError, match="groups: myo1, myo2"):
        read_recording(path, ReadOptions(channels="upper"))


def test_float_volts_stay_volts_at_the_database_rate(tmp_path):
    rng = np.random.default_rng(2)
    n = 4000
    stim = np.repeat([0, 3, 0, 7], n // 4)
    reps = np.repeat([0, 1, 0, 1], n // 4)
    emg = rng.normal(0, 3e-5, (n, 12))  # Delsys Trigno: volts
    rec = load_recording(ninapro_file(tmp_path / "S1_E1_A1.mat", emg, stim, reps))
    assert rec.meta["database"] == 2 and rec.rate_hz == 2000.0 and rec.units == "V"
    np.testing.assert_allclose(rec.emg, emg)  # not rounded into int8 zeros
    assert rec.duration_s == pytest.approx(2.0)
    db8 = load_recording(
        ninapro_file(tmp_path / "db8.mat", rng.normal(0, 3e-5, (n, 16)), stim, reps)
    )
    assert db8.meta["database"] == 8 and db8.rate_hz == 1111.0
    forced = load_recording(tmp_path / "S1_E1_A1.mat", ReadOptions(ninapro_db=4))
    assert forced.meta["database"] == 4 and "Cometa" in forced.meta["notices"][0]


def test_refuses_what_it_cannot_read_right(tmp_path):
    n = 100
    stim, reps = np.zeros(n), np.ones(n)
    odd = ninapro_file(tmp_path / "odd.mat", np.zeros((n, 9)) + 0.5, stim, reps)
    with pytest.raises(RecordingError, match="cannot tell which NinaPro database.*--ninapro-db"):
        load_recording(odd)
    myo = ninapro_file(tmp_path / "myo.mat", np.full((n, 16), 0.25), stim, reps)
    with pytest.raises(RecordingError, match="DB5 EMG should be int8"):
        load_recording(myo, ReadOptions(ninapro_db=5))
    with pytest.raises(RecordingError, match="'emg' has 16 columns, NinaPro DB2 12"):
        load_recording(myo, ReadOptions(ninapro_db=2))
    with pytest.raises(RecordingError, match="DB42 is not supported"):
        load_recording(myo, ReadOptions(ninapro_db=42))
    glove_only = tmp_path / "db9.mat"
    scipy.io.savemat(glove_only, {"glove": np.zeros((n, 22))})
    with pytest.raises(RecordingError, match="no 'emg' field .NinaPro DB9"):
        load_recording(glove_only)
    v73 = tmp_path / "v73.mat"
    header = (
        b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan 1 2024 HDF5 schema 1.00 ."
    )
    v73.write_bytes(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02IM" + b"\0" * 512)
    with pytest.raises(RecordingError, match="v7.3 .HDF5. file"):
        load_recording(v73)
    bad = ninapro_file(tmp_path / "nan.mat", np.full((n, 12), np.nan), stim, reps)
    with pytest.raises(RecordingError, match="NaN"):
        load_recording(bad)
    assert set(DATABASES) == {1, 2, 3, 4, 5, 6, 7, 8}


@pytest.mark.slow
def test_method1_trains_from_a_ninapro_file(libemg_dir, tmp_path):
    from services.decoder.methods.base import load_method

    path = real_db5_like(libemg_dir, tmp_path)
    out = tmp_path / "m1.npz"
    res = subprocess.run(
        teleop(
            "train",
            str(path),
            "--method",
            "hybrid",
            "--out",
            str(out),
            "--channels",
            "myo1",
            "--classes",
            "rest=0,spread=5,contraction=6",
            "--set",
            "n_trees=20",
            "--set",
            "krr_max_samples=300",
            "--set",
            "krr_cv_samples=200",
        ),  # fmt: skip
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "NinaPro DB5" in res.stdout and "ETA" in res.stdout
    method = load_method(out, "hybrid")
    assert method.channels_ == 8 and method.rate_hz_ == 200.0
    assert set(method.summary_["class_counts"]) == {"normal", "spread", "contraction"}


def test_the_emg_source_loads_scipy_io_only_to_read_a_mat_file(tmp_path):
    """Half a second of every source's start-up (and of `run emg_source --help`) went to
    importing scipy.io for NinaPro files that most sessions never read."""
    probe = f"""
import sys
from pathlib import Path
import services.emg_source.service
print("scipy.io" in sys.modules)
from common.ninapro import load_ninapro
from common.recording import RecordingError
try:
    load_ninapro(Path({str(tmp_path / "missing.mat")!r}))
except RecordingError:
    print("refused")
print("scipy.io" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "refused", "True"], out.stderr
