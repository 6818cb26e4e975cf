"""Writing results safely: atomic text/JSON/CSV writes (temporary file + rename), ``-`` for stdout."""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_text_atomic", "write_bytes_atomic", "write_json", "to_jsonable"]


def to_jsonable(obj: Any) -> Any:
    """numpy arrays/scalars -> lists/floats, recursively; non-finite floats -> None (JSON has no NaN)."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer, int)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if hasattr(obj, "value") and hasattr(obj, "name"):  # enums
        return obj.value
    return obj


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and an atomic rename;
    ``path == "-"`` writes to stdout.  No half-written file is ever left behind."""
    if str(path) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` (e.g. a PNG) to the file ``path`` via a temporary file and an atomic rename.

    An existing path that is not a regular file or a directory (``/dev/stdout``, ``/dev/null``, a
    FIFO) is written to directly: renaming onto it would replace the device node with a file."""
    path = Path(path)
    if path.exists() and not path.is_file() and not path.is_dir():
        with open(path, "wb") as fh:
            fh.write(data)
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            # mkstemp creates the file 0600; give the result the usual mode of a new output file
            # (an existing file keeps its own), so outputs stay readable as with a plain open()
            os.fchmod(fh.fileno(), path.stat().st_mode & 0o777 if path.exists() else 0o644)
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: str | os.PathLike, document: dict) -> None:
    """JSON (finite numbers only; NaN/inf become null) written atomically, or to stdout for ``-``."""
    write_text_atomic(path, json.dumps(to_jsonable(document), indent=2, allow_nan=False) + "\n")
