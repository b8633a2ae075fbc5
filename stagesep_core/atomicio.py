"""Atomic file output: a file appears complete or not at all.

Every file the CLI writes goes through :func:`atomic_open`: the data goes to a
temporary file in the target's directory, which is renamed onto the target
only when writing has succeeded.  On any error -- a full disk, a bug, Ctrl-C --
the temporary file is removed and an existing target is left as it was.
:func:`check_output_path` tests a target before any computation starts, so a
typo in ``--out`` costs nothing.

A symbolic link is kept: its target is replaced.  :func:`check_output_path` refuses a
target that exists and is not a regular file (``/dev/null``, a FIFO, a socket): it cannot
be replaced as a whole, and a rename onto it would destroy it (as root, ``/dev/null``
itself).  :func:`atomic_open` alone (no check) writes such a target directly.
"""

from __future__ import annotations

import math
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .inputs.parameters import InputError

__all__ = ["OutputError", "check_output_path", "check_distinct", "beside_inputs", "atomic_open",
           "json_safe"]


def json_safe(x):
    """``x`` with every non-finite float (NaN, inf) as None, recursively through dicts,
    lists and tuples, numpy scalars as Python numbers: the one NaN -> null rule of the
    JSON the package writes (JSON has no NaN)."""
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if hasattr(x, "item") and getattr(x, "ndim", None) == 0:      # numpy scalar
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


class OutputError(OSError):
    """Writing an output file failed (disk full, permissions, ...); names the file."""

    def __init__(self, path, reason: str):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"cannot write {self.path}: {reason}")


def _is_special(path: Path) -> bool:
    return path.exists() and not path.is_file() and not path.is_dir()


def check_output_path(path, flag: str = "--out") -> Path:
    """Check that ``path`` can be written, before any work is done.

    The name must not be empty, must not be a directory, and its directory
    must exist and be writable.

    Raises
    ------
    InputError
        Naming ``flag``, the path and what is wrong.
    """
    if path is None or not isinstance(path, (str, os.PathLike)):
        raise InputError(flag, path, "must be a file name")
    text = os.fspath(path)
    if not str(text).strip():
        raise InputError(flag, text, "must be a file name (got an empty string)")
    p = Path(text)
    if p.is_dir():
        raise InputError(flag, text, "is a directory; give a file name")
    if _is_special(p) or (p.is_symlink() and _is_special(Path(os.path.realpath(p)))):
        raise InputError(flag, text, f"is not a regular file ({_kind(p)}): it cannot be "
                         "replaced as a whole, and a rename would destroy it; give a file name")
    if p.is_symlink() and not p.exists():       # written through the link: its target's folder
        target = Path(os.path.realpath(p))
        if not target.parent.is_dir():
            raise InputError(flag, text, f"is a symlink to {str(target)!r}, whose directory "
                             "does not exist")
        p = target
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(flag, text, f"directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(flag, text, f"directory {str(parent)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(flag, text, "exists and is not writable")
    if p.is_file() and not p.stat().st_mode & 0o222:   # read-only: kept even for root
        raise InputError(flag, text, "exists and is read-only (no write permission bit); "
                         "chmod u+w it to replace it")
    return Path(text)


def _kind(p: Path) -> str:
    import stat

    mode = os.stat(p).st_mode
    return ("a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a special file")


def beside_inputs(vehicle_path) -> dict:
    """The files a command reads beside a vehicle file without being told:
    ``{what: path}`` of ``<stem>-dispersions.toml`` and ``<stem>-requirements.toml`` (whether
    they exist or not: an output written there would become the next run's input)."""
    if vehicle_path is None or not str(vehicle_path).strip():
        return {}
    p = Path(vehicle_path)
    return {f"{p.stem}-{kind}.toml beside --vehicle": p.with_name(f"{p.stem}-{kind}.toml")
            for kind in ("dispersions", "requirements")}


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:                    # one does not exist yet: compare the resolved names
        return os.path.realpath(a) == os.path.realpath(b)


def check_distinct(outputs: dict, inputs: dict | None = None) -> None:
    """Refuse two outputs that are one file, or an output that is an input file.

    Parameters
    ----------
    outputs, inputs : dict
        ``{flag: path or None}`` (None: not given).  The inputs include the implicit
        ones (:func:`beside_inputs` of the vehicle file).

    Raises
    ------
    InputError
        Naming the later flag, its path and the flag it collides with: writing it
        would replace the other output (or the input) with this one.
    """
    seen = [(f, p) for f, p in (inputs or {}).items() if p is not None and str(p).strip()]
    outs = [(f, p) for f, p in outputs.items() if p is not None and str(p).strip()]
    for flag, path in outs:
        if _is_special(Path(path)):                # /dev/null twice is fine
            continue
        for other, opath in seen:
            if _same_file(path, opath):
                kind = "output" if other in outputs else "input"
                raise InputError(flag, os.fspath(path), f"is the same file as {other} (an "
                                 f"{kind}); give each output its own file")
        seen.append((flag, path))


@contextmanager
def atomic_open(path, mode: str = "w", *, newline: str | None = "", encoding: str = "utf-8"):
    """Open ``path`` for writing, atomically (see the module docstring).

    Yields a file object; on leaving the block without an exception the file
    is flushed, synced and renamed onto ``path`` (keeping an existing file's
    permission bits).  Any exception, KeyboardInterrupt included, removes the
    temporary file and is re-raised; OSErrors of the writing itself become
    :class:`OutputError` naming ``path``.
    """
    p = Path(path)
    if p.is_symlink():          # write the link's target: the link itself is kept
        p = Path(os.path.realpath(p))
    binary = "b" in mode
    kw = {} if binary else {"newline": newline, "encoding": encoding}
    if _is_special(p):
        try:
            with open(p, mode, **kw) as fh:
                yield fh
        except OSError as exc:
            raise OutputError(p, exc.strerror or str(exc)) from None
        return
    directory = p.parent if str(p.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=directory)
    except OSError as exc:
        raise OutputError(p, exc.strerror or str(exc)) from None
    try:
        with os.fdopen(fd, mode, **kw) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        mode_bits = p.stat().st_mode & 0o7777 if p.exists() else 0o666 & ~_umask()
        os.chmod(tmp, mode_bits)
        os.replace(tmp, p)
    except OSError as exc:
        _remove(tmp)
        raise OutputError(p, exc.strerror or str(exc)) from None
    except BaseException:
        _remove(tmp)
        raise


def _remove(tmp) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old
