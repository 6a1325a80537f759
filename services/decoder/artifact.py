"""Model artifacts: one ``.npz`` of plain arrays plus a JSON header. No pickle anywhere.

The header records the method, its parameters, a summary of the training data, the library
versions and a SHA-256 digest of the arrays. Loading uses ``allow_pickle=False``, so a file from
someone else cannot run code, and checks the digest, so a file changed after it was written
(damaged, or edited by hand) is refused with a message saying so.
"""

from __future__ import annotations

import hashlib
import json
import platform
import zipfile
import zlib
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
    if not zipfile.is_zipfile(path):
        raise error(f"{path} is damaged or not a teleop {what} (not an .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except ValueError as exc:
        if "pickle" in str(exc):
            raise error(
                f"{path} holds pickled Python objects, which teleop never loads (a teleop "
                f"{what} has only plain arrays): it was not written by teleop, or was altered"
            ) from exc
        raise error(f"{path} is not a teleop {what} (.npz of plain arrays): {exc}") from exc
    except (OSError, EOFError, zlib.error, zipfile.BadZipFile) as exc:
        raise error(
            f"{path} is damaged or not a teleop {what} (.npz of plain arrays): {exc}"
        ) from exc


def digest(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 over the arrays' names, dtypes, shapes and bytes, in name order (hex)."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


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
    head = dict(header, format=FORMAT, version=VERSION, method=method, digest=digest(arrays))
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
    try:
        header = json.loads(str(arrays.pop("header")))
    except ValueError as exc:
        raise ArtifactError(f"{path}: its header is not JSON ({exc})") from exc
    if not isinstance(header, dict):
        raise ArtifactError(f"{path}: its header is not a JSON object")
    if header.get("format") != FORMAT or header.get("version") != VERSION:
        raise ArtifactError(
            f"{path} is format {header.get('format')!r} v{header.get('version')},"
            f" expected {FORMAT!r} v{VERSION}"
        )
    if header.get("method") != method:
        raise ArtifactError(
            f"{path} is a model for method {header.get('method')!r}, not {method!r}"
        )
    if "digest" in header and header["digest"] != digest(arrays):
        raise ArtifactError(
            f"{path}: its arrays do not match the digest its header records: the file was "
            "changed after it was written (damaged or edited); train it again or get a new copy"
        )
    return header, arrays
