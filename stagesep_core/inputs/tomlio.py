"""The one TOML reader of the package: vehicle, requirements and dispersion files.

Every failure -- a missing, unreadable, too large or binary file, a directory,
invalid TOML, nesting too deep -- is one :class:`InputError` naming the file's
parameter (``vehicle``, ``--requirements``, ``--dispersions``) and why.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

from .parameters import InputError

__all__ = ["MAX_TOML_BYTES", "read_toml"]

#: Largest file read as TOML, bytes (a vehicle file is a few hundred bytes).
MAX_TOML_BYTES = 1 << 20


def read_toml(path, what: str = "vehicle") -> dict:
    """Parse a TOML file; any failure is one :class:`InputError` naming ``what`` and the file.

    Covers a missing, unreadable or too large file, a directory, bytes that
    are not UTF-8 (binary files), invalid TOML and nesting too deep to parse.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(what, path, "must be a file name (a str or path)")
    shown = str(path)
    if not shown:
        raise InputError(what, shown, "must be a file name (got an empty string)")
    path = Path(path)
    try:
        if path.is_dir():
            raise InputError(what, shown, "is a directory, not a TOML file")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_TOML_BYTES + 1)
    except FileNotFoundError:
        raise InputError(what, shown, "file not found") from None
    except OSError as exc:
        raise InputError(what, shown, f"cannot be read: {exc.strerror or exc}") from None
    if len(raw) > MAX_TOML_BYTES:
        raise InputError(what, shown, f"is larger than {MAX_TOML_BYTES} bytes; not a TOML input file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(what, shown, f"is not UTF-8 text (byte {exc.start}); a binary file?") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(what, shown, f"is not valid TOML ({exc})") from None
    except RecursionError:
        raise InputError(what, shown, "is nested too deeply to be a TOML input file") from None
