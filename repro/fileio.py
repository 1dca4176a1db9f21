"""File output for results, each file written atomically: a temporary file in the same folder,
flushed and fsynced, then renamed into place, so a crash leaves the old file or the new one,
never half of one."""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import secrets
import zipfile
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from repro.errors import ReproError

TMP_PREFIX = ".tmp-"


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically: a temporary file in the same folder (created with
    the permissions an ordinary ``open(path, "w")`` gives), fsynced, then renamed into place.
    ``ReproError`` if the folder is unwritable or full. Returns ``Path(path)``."""
    path = Path(path)
    tmp = path.with_name(f"{TMP_PREFIX}{path.name}.{os.getpid()}.{secrets.token_hex(4)}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        raise ReproError(f"cannot write {path.name} ({exc.strerror})", str(path.parent)) from None
    finally:
        # Nothing to clean up when the temporary was never made; and a cleanup that fails
        # (a read-only file system answers EROFS even for a missing file) must not replace
        # the one-line error above with its own.
        with contextlib.suppress(OSError):
            tmp.unlink()
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8, line endings exactly as given) atomically to ``path``."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def format_value(v) -> str:
    """CSV cell text: ints as integers, floats by their shortest round-trip repr."""
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return str(v)


def csv_text(columns: Sequence[str], rows: Iterable[dict]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([format_value(row[c]) for c in columns])
    return out.getvalue()


def write_json(path: Path, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n")


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> str:
    """An .npz of ``arrays``, written atomically (keys sorted, so the bytes are stable).
    Returns the SHA-256 of the bytes written (hex), by which a reader can tell the file."""
    buf = io.BytesIO()
    # numpy.savez stamps each member with the current time; a fixed stamp keeps reruns
    # byte-identical while numpy.load reads the file as usual.
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key in sorted(arrays):
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(arrays[key]), allow_pickle=False)
            zf.writestr(info, member.getvalue())
    data = buf.getvalue()
    atomic_write_bytes(path, data)
    return hashlib.sha256(data).hexdigest()


def remove_stale_temporaries(folder: Path) -> None:
    """Temporary files a killed run left behind."""
    if folder.is_dir():
        for p in folder.iterdir():
            if p.name.startswith(TMP_PREFIX):
                with contextlib.suppress(OSError):
                    p.unlink()
