"""Output paths, checked before any work starts, files written whole, strict JSON.

Every command checks each path it will write (``--out``, ``--rerun``,
``--video``, ``--json``, ``--plot``) before its first trial: a folder is
created and a probe file written and removed in it, so that an existing
file, a read-only file system or a missing permission is a one-line error
and not a traceback after an hour of trials.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import pathlib
import tempfile

import numpy as np

from runs.errors import UserError

__all__ = ["dumps_json", "file_mode", "remove_stale", "writable_dir", "writable_file",
           "write_json_atomic", "write_text_atomic"]


def _reason(error: OSError) -> str:
    return error.strerror or type(error).__name__


def _probe(folder: pathlib.Path) -> None:
    fd, name = tempfile.mkstemp(dir=folder, prefix=".synvis-probe-")
    os.close(fd)
    os.unlink(name)


def writable_dir(path, flag: str = "--out") -> pathlib.Path:
    """``path`` as a folder this process can write in, created if missing."""
    out = pathlib.Path(path)
    if out.exists() and not out.is_dir():
        raise UserError(f"{flag} {str(out)!r} is a file, not a folder")
    missing = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
        _probe(out)
    except OSError as error:
        for made in missing:  # leave no empty folder behind
            with contextlib.suppress(OSError):
                made.rmdir()
        raise UserError(f"cannot write to {flag} {str(out)!r}: {_reason(error)}") from None
    return out


def writable_file(path, flag: str, suffixes: tuple[str, ...] = ()) -> pathlib.Path:
    """``path`` as a file this process can create (its folder made if missing)."""
    target = pathlib.Path(path)
    if target.is_dir():
        raise UserError(f"{flag} {str(target)!r} is a folder, not a file")
    if suffixes and target.suffix.lower() not in suffixes:
        raise UserError(f"{flag} {str(target)!r} must end in {' or '.join(suffixes)}")
    if target.exists() and not os.access(target, os.W_OK):
        raise UserError(f"cannot write to {flag} {str(target)!r}: Permission denied")
    writable_dir(target.parent if str(target.parent) else ".", flag=f"{flag}'s folder")
    return target


def remove_stale(folder, names) -> None:
    """Remove the files ``names`` of ``folder`` that a command owns but this run does not
    write, so that no older output stands beside the new ones as if it were theirs."""
    for name in names:
        path = pathlib.Path(folder) / name
        if path.is_file() or path.is_symlink():
            path.unlink()


def file_mode() -> int:
    """The mode a plain ``open(path, 'w')`` gives a new file (0666 less the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_text_atomic(path, text: str) -> None:
    """Write text so that a reader sees either the old file or the whole new one."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, file_mode())  # mkstemp's 0600 would differ from every other output
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _finite(data):
    """``data`` with every non-finite float (NaN, inf; numpy's too) as None and numpy
    scalars and arrays as Python numbers and lists."""
    if isinstance(data, dict):
        return {key: _finite(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [_finite(value) for value in data]
    if isinstance(data, np.ndarray):
        return _finite(data.tolist())
    if isinstance(data, np.generic):
        data = data.item()
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def dumps_json(data, **options) -> str:
    """Strict JSON text of ``data`` (``options``: json.dumps's indent, sort_keys):
    null where a number is NaN or infinite, which no strict parser reads."""
    return json.dumps(_finite(data), allow_nan=False, **options)


def write_json_atomic(path, data) -> None:
    write_text_atomic(path, dumps_json(data, indent=1, sort_keys=True))
