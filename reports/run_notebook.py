#!/usr/bin/env python
"""Run one workbook notebook with parameters; an unknown parameter is an error.

papermill only warns about a parameter the notebook does not declare and runs
the defaults; this wrapper refuses it before starting a kernel (the declared
parameters come from ``papermill.inspect_notebook``), reads every value as
YAML (``-p cases [2]`` is the list ``[2]``, ``-p spin 25`` a number,
``-p vehicle examples/kestrel.toml`` a string), makes a relative ``vehicle``
path absolute, runs the kernel ``python3`` in ``notebooks/`` and reports a
failing parameter check in one line.  Usage::

    .venv/bin/python reports/run_notebook.py notebooks/02_phase2_hinging.ipynb out.ipynb \\
        -p cases [2] -p vehicle examples/kestrel.toml

Exit codes: 0 done, 2 bad parameter (unknown, wrong type or bad value), 1 other failure.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK_DIR = ROOT / "notebooks"
KERNEL = "python3"
#: Kernel options: no log lines on the build's stderr (TCP notice, the
#: KeyboardInterrupt the kernel logs when it is shut down).
KERNEL_ARGS = ["--IPKernelApp.log_level=CRITICAL"]


class UnknownParameter(ValueError):
    """A parameter the notebook does not declare."""


def declared_parameters(notebook: Path) -> dict:
    """The notebook's parameters, ``{name: papermill's inspection}``."""
    import papermill as pm

    return pm.inspect_notebook(str(notebook))


def check_known(notebook: Path, params: dict) -> None:
    """Raise :class:`UnknownParameter` naming the first parameter ``notebook`` lacks."""
    declared = declared_parameters(notebook)
    for name, value in params.items():
        if name not in declared:
            raise UnknownParameter(f"{name} = {value!r}: unknown parameter of {notebook.name}; "
                                   f"allowed: {', '.join(declared)}")


def resolve_paths(params: dict, base: Path) -> dict:
    """``vehicle`` and ``requirements`` as absolute paths (the kernel runs in notebooks/):
    relative to ``base`` (the caller's folder), else to the project root, else to
    ``notebooks/`` (``../examples/kestrel.toml``, as a notebook's own cell writes it)."""
    out = dict(params)
    for key in ("vehicle", "requirements"):
        if isinstance(out.get(key), str):
            p = Path(out[key]).expanduser()
            if not p.is_absolute():
                p = next((d / p for d in (base, ROOT, NOTEBOOK_DIR) if (d / p).exists()), base / p)
            out[key] = str(p.resolve())
    return out


#: Jupyter, IPython and matplotlib state of a run started here (as the Makefile sets it):
#: in the project's .build/, never in $HOME.
STATE_DIRS = {"JUPYTER_CONFIG_DIR": ".build/jupyter/config", "JUPYTER_DATA_DIR":
              ".build/jupyter/data", "JUPYTER_RUNTIME_DIR": ".build/jupyter/runtime",
              "IPYTHONDIR": ".build/ipython", "MPLCONFIGDIR": ".build/mpl"}


def keep_state_local() -> None:
    """Point the unset state folders of :data:`STATE_DIRS` into .build/ (and create them)."""
    import os

    for var, rel in STATE_DIRS.items():
        if not os.environ.get(var):
            os.environ[var] = str(ROOT / rel)
        Path(os.environ[var]).mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("MPLBACKEND", "Agg")


def execute(notebook: Path, output: Path | None, params: dict, **kw):
    """``papermill.execute_notebook`` as the project runs it (kernel, folder, quiet)."""
    import papermill as pm

    check_known(notebook, params)
    return pm.execute_notebook(str(notebook), None if output is None else str(output),
                               parameters=params, kernel_name=KERNEL, progress_bar=False,
                               log_output=False, request_save_on_cell_execute=False,
                               extra_arguments=KERNEL_ARGS,
                               resources={"metadata": {"path": str(NOTEBOOK_DIR)}}, **kw)


def error_line(exc) -> str:
    """One line for a failed run: the notebook's ParameterError, or the error's last line."""
    ename = getattr(exc, "ename", type(exc).__name__)
    evalue = getattr(exc, "evalue", str(exc))
    return f"{ename}: {evalue}".strip().splitlines()[-1]


#: YAML 1.2 numbers: YAML 1.1 (PyYAML) reads ``1e6`` (no dot) as the string "1e6".
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$"
                       r"|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$")


def yaml_value(text: str):
    """A ``-p`` value read as YAML, numbers as YAML 1.2 reads them (``1e6`` is a float);
    quoted values stay strings.  An empty value is refused (write ``null`` for None)."""
    import yaml

    if not text.strip():
        raise ValueError("is empty; give a value (null for None)")

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12,
                                 list("-+0123456789."))
    return yaml.load(text, Loader=Loader)  # noqa: S506 - a SafeLoader subclass


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def output_refusal(output: Path, notebook: Path, params: dict) -> str:
    """Why ``output`` must not be written ('' if it may), before any work: a folder, a
    missing folder, not a regular file (a FIFO, a device: a rename would replace it), or one
    of the run's inputs: the notebook, ``vehicle``, ``requirements`` or the files the
    notebooks read beside the vehicle (``<stem>-dispersions.toml``, ``-requirements.toml``)."""
    from stagesep_core.atomicio import beside_inputs, check_output_path
    from stagesep_core.inputs.parameters import InputError

    if _same_file(notebook, output):
        return ("is the input notebook; give another file (the executed outputs would replace "
                "the notebook's source)")
    if output.is_dir():
        return "is a directory"
    if not output.resolve().parent.is_dir():
        return "its directory does not exist"
    try:
        check_output_path(output, "output")
    except InputError as exc:
        return str(exc).split(": ", 1)[1]
    inputs = {k: params.get(k) for k in ("vehicle", "requirements") if isinstance(params.get(k), str)}
    inputs.update(beside_inputs(params.get("vehicle") if isinstance(params.get("vehicle"), str)
                                else None))
    for what, path in inputs.items():
        if _same_file(output, Path(path)):
            return f"is the same file as {what} (an input); give another file"
    return ""


def _complete_notebook(path: Path) -> bool:
    """``path`` holds a whole notebook (not one cut short by a full disk)."""
    try:
        return bool(json.loads(path.read_text(encoding="utf-8"))["cells"])
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        return False


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (exit 2), as stagesep's, no usage dump."""

    def error(self, message):
        self.exit(2, f"error: {message}\n")


def main(argv=None) -> int:
    import yaml

    from stagesep_core.signals import Terminated, exit_code, handled_signals

    ap = OneLineParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("notebook", type=Path)
    ap.add_argument("output", type=Path)
    ap.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                    metavar=("NAME", "VALUE"), help="a parameter; VALUE is read as YAML")
    args = ap.parse_args(argv)
    keep_state_local()
    params = {}
    for name, value in args.parameter:
        try:
            params[name] = yaml_value(value)
        except yaml.YAMLError as exc:
            print(f"error: {name} = {value!r}: is not valid YAML ({exc})".splitlines()[0] + ")",
                  file=sys.stderr)
            return 2
        except ValueError as exc:
            print(f"error: {name} = {value!r}: {exc}", file=sys.stderr)
            return 2
    if not args.notebook.is_file():
        print(f"error: notebook = {str(args.notebook)!r}: "
              + ("is not a file" if args.notebook.exists() else "file not found"), file=sys.stderr)
        return 2
    try:                                     # a notebook: JSON with cells (else papermill's traceback)
        json.loads(args.notebook.read_text(encoding="utf-8"))["cells"]
    except (UnicodeDecodeError, ValueError, KeyError, TypeError):
        print(f"error: notebook = {str(args.notebook)!r}: is not a Jupyter notebook "
              "(.ipynb JSON with cells)", file=sys.stderr)
        return 2
    params = resolve_paths(params, Path.cwd())
    refusal = output_refusal(args.output, args.notebook, params)
    if refusal:
        print(f"error: output = {str(args.output)!r}: {refusal}", file=sys.stderr)
        return 2
    out = args.output.resolve()
    tmp = out.with_name(f".{out.stem}.part.ipynb")     # papermill wants .ipynb
    try:
        with handled_signals():
            execute(args.notebook.resolve(), tmp, params)
            os.replace(tmp, out)
    except UnknownParameter as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:        # Ctrl-C, SIGTERM, SIGHUP: the old output is kept
        what = f"terminated ({exc.name})" if isinstance(exc, Terminated) else "interrupted"
        print(f"error: {what}; {args.output} was not written", file=sys.stderr)
        return exit_code(exc)
    except OSError as exc:                   # a full disk, a lost folder: the old output is kept
        print(f"error: cannot write {args.output}: {exc.strerror or exc}; the old file, if any, "
              "is kept", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - papermill's execution error, one line
        line = error_line(exc)
        if _complete_notebook(tmp):          # the failed run, its error shown in the output
            os.replace(tmp, out)
        print(f"error: {line}", file=sys.stderr)
        return 2 if line.startswith("ParameterError") else 1
    finally:
        if tmp.exists():
            tmp.unlink()
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
