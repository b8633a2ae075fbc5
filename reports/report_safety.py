"""The report build's safeguards: files replaced together, cache entries checked, the
vehicle's identity, the vehicle's name as text (issue 14, items 3, 5 and 6).

Used by :mod:`build_report`; kept apart so that module stays one page per step.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

__all__ = ["read_cached", "escape_name", "replace_together", "vehicle_identity", "reusable"]


def _log(msg: str) -> None:
    print(f"[report] {msg}", flush=True)


def read_cached(path: Path):
    """The cached executed notebook, or None (and the entry removed) when it cannot be
    read: a truncated or corrupt entry is discarded and the notebook executed again."""
    import nbformat

    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        return nb
    except Exception as exc:  # noqa: BLE001 - any unreadable entry is rebuilt
        _log(f"discarded the corrupt cache entry {path.name} ({type(exc).__name__}); "
             "executing again")
        path.unlink(missing_ok=True)
        return None


def escape_name(cells: list, name: str) -> None:
    """The vehicle's name (from a file anyone may write) as text, never markup: in
    Markdown and HTML it is escaped (``<script>`` is shown, not run; ``_``, ``$`` do not
    start emphasis or math), wherever a cell or an output writes it."""
    from stagesep_core.inputs.textsafe import html_text, markdown_text

    md, html = markdown_text(name), html_text(name)
    if md == name and html == name:
        return
    for cell in cells:
        if cell.cell_type == "markdown":
            cell.source = cell.source.replace(name, md)
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if isinstance(data.get("text/markdown"), str):
                data["text/markdown"] = data["text/markdown"].replace(name, md)
            if isinstance(data.get("text/html"), str):
                data["text/html"] = data["text/html"].replace(name, html)


def replace_together(files: dict) -> None:
    """Write ``{path: bytes}``: each to a temporary file first, then all renamed with
    SIGINT/SIGTERM/SIGHUP held back, so the report's HTML and PDF are replaced together
    or (an error or a signal before the renames) not at all."""
    import signal

    tmps = {}
    try:
        for path, data in files.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmps[path] = tmp
            tmp.write_bytes(data)
        held = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        try:
            for path, tmp in tmps.items():
                os.replace(tmp, path)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
    finally:
        for tmp in tmps.values():
            tmp.unlink(missing_ok=True)


def vehicle_identity(vehicle) -> dict | None:
    """The vehicle a build is of: its resolved path and content hash (None: Scanner).
    Two files with the same stem are two vehicles."""
    if not vehicle:
        return None
    path = Path(vehicle).resolve()
    data = path.read_bytes() if path.is_file() else b""
    return {"path": str(path), "sha256": hashlib.sha256(data).hexdigest()}


def reusable(info_path: Path, build_dir: Path, identity, notebooks) -> str:
    """Why the last build cannot be reused ('' if it can)."""
    try:
        info = json.loads(info_path.read_text())
        int(info["epoch"]), str(info["commit"])
    except (OSError, ValueError, KeyError, TypeError):
        return f"no complete earlier build of this vehicle in {build_dir}"
    if info.get("vehicle") != identity:
        return "the last build under this name was of another vehicle file (or its content changed)"
    missing = [n for n in notebooks if not (build_dir / "executed" / n).is_file()]
    return f"executed notebook {missing[0]} missing in {build_dir}" if missing else ""
