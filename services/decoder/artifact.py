"""Model artifacts: one ``.npz`` of plain arrays plus a JSON header. No pickle anywhere.

The header records the method, its parameters, a summary of the training data and the library
versions. Loading uses ``allow_pickle=False``, so a file from someone else cannot run code.
"""

from __future__ import annotations

import json
import platform
import zipfile
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = "teleop-model"
VERSION = 1


class ArtifactError(ValueError):
    """A model file that cannot be used; the message says why."""


def read_npz(path: Path, what: str, error: type[Exception]) -> dict[str, np.ndarray]:
    """All arrays of ``path``, never unpickling; raise ``error`` saying what is wrong."""
    if not path.is_file():
        raise error(f"{what} {path} does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise error(f"{path} is not a teleop {what} (.npz without pickled objects): {exc}") from exc


def library_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("numpy", "scipy", "scikit-learn", "emg-subspace-teleop"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "unknown"
    return out


def save_artifact(
    path: str | Path, method: str, arrays: dict[str, np.ndarray], header: dict[str, Any]
) -> Path:
    path = Path(path)
    head = dict(header, format=FORMAT, version=VERSION, method=method)
    head.setdefault("libraries", library_versions())
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as fh:
        np.savez_compressed(fh, header=np.array(json.dumps(head)), **arrays)
    return path


def load_artifact(path: str | Path, method: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a model file and check it was made for ``method``."""
    path = Path(path)
    arrays = read_npz(path, "model file", ArtifactError)
    if "header" not in arrays:
        raise ArtifactError(f"{path} has no header: not a teleop model file")
    header = json.loads(str(arrays.pop("header")))
    if header.get("format") != FORMAT or header.get("version") != VERSION:
        raise ArtifactError(
            f"{path} is format {header.get('format')!r} v{header.get('version')},"
            f" expected {FORMAT!r} v{VERSION}"
        )
    if header.get("method") != method:
        raise ArtifactError(
            f"{path} is a model for method {header.get('method')!r}, not {method!r}"
        )
    return header, arrays
