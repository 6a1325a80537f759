"""Reading the project's ``.npz`` files (recordings, models) without ever unpickling."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np


def read_npz(path: Path, what: str, error: type[Exception]) -> dict[str, np.ndarray]:
    """All arrays of ``path``; raise ``error`` naming ``what`` the file should have been."""
    if not path.is_file():
        raise error(f"{what} {path} does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise error(f"{path} is not a teleop {what} (.npz without pickled objects): {exc}") from exc
