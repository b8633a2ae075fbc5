"""JupyterLab in a real browser (issue 17, item 6): notebook 3's sliders redraw the figure.

Starts ``jupyter lab`` headless (as ``make lab LAB_ARGS=--no-browser``) on a copy of
notebook 3 (the vehicle path is found from the repository root), opens it in Debian's headless Chromium, sets ``interactive = True`` and the README's
root-relative ``vehicle = "examples/kestrel.toml"`` in the parameters cell, runs only the
first three code cells and the Explore cell, checks the spacing slider is in the study's
unit (m for Kestrel), drags it with the mouse and waits for the figure to change.

The browser is driven over the Chrome DevTools protocol with ``websocket-client`` (already
a pinned dependency of Jupyter). Slow (a minute or two): runs only with
``STAGESEP_SLOW_TESTS=1``; needs ``/usr/bin/chromium`` (``make sysdeps-browser``).
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = "03_sensitivity_spacing_spin.ipynb"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

pytestmark = [
    pytest.mark.slow,      # a browser: CI
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium (make sysdeps-browser)"),
]


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_http(url: str, timeout: float) -> bytes:
    end = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=5) as r:
                return r.read()
        except OSError:
            if time.monotonic() > end:
                raise
            time.sleep(0.5)


class Page:
    """One browser tab over the DevTools protocol."""

    def __init__(self, ws_url: str):
        import websocket

        self.ws = websocket.create_connection(ws_url, timeout=120, suppress_origin=True)
        self.n = 0

    def call(self, method: str, **params):
        self.n += 1
        self.ws.send(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.n:
                assert "error" not in msg, msg
                return msg["result"]

    def js(self, expr: str):
        res = self.call("Runtime.evaluate", expression=expr, awaitPromise=True,
                        returnByValue=True)
        assert "exceptionDetails" not in res, res["exceptionDetails"]
        return res["result"].get("value")

    def until(self, expr: str, timeout: float = 120.0, what: str = ""):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            value = self.js(expr)
            if value:
                return value
            time.sleep(0.5)
        raise AssertionError(f"timed out waiting for {what or expr}")


#: Runs, in the open notebook, the parameters cell (edited), the next two code cells and
#: the Explore cell; returns the indices run.
_RUN = """(async () => {
  const app = window.jupyterapp, panel = app.shell.currentWidget;
  await panel.context.ready; await panel.sessionContext.ready;
  const nb = panel.content, cells = nb.widgets;
  const code = cells.map((c, i) => [c, i]).filter(([c]) => c.model.type === 'code');
  const [params] = code[0];
  let src = params.model.sharedModel.getSource()
      .replace('interactive: bool = False', 'interactive: bool = True')
      .replace('vehicle: str = None', 'vehicle: str = "examples/kestrel.toml"');
  params.model.sharedModel.setSource(src);
  const explore = code.find(([c]) => c.model.sharedModel.getSource().startsWith('if interactive'));
  const run = [code[0][1], code[1][1], code[2][1], explore[1]];
  for (const i of run) {
    nb.activeCellIndex = i;
    await app.commands.execute('notebook:run-cell');
    await new Promise(r => setTimeout(r, 200));
  }
  return JSON.stringify({run, explore: explore[1]});
})()"""


def _explore_state(index: int) -> str:
    return f"""(() => {{
  const cell = window.jupyterapp.shell.currentWidget.content.widgets[{index}].node;
  const img = cell.querySelector('.jp-OutputArea img');
  const label = cell.querySelector('.widget-slider .widget-label');
  const handle = cell.querySelector('.widget-slider .noUi-handle');
  if (!img || !label || !handle) return '';
  const r = handle.getBoundingClientRect();
  return JSON.stringify({{src: img.src.slice(-200) + img.src.length, label: label.textContent,
                         x: r.x + r.width / 2, y: r.y + r.height / 2,
                         text: cell.querySelector('.jp-OutputArea').innerText.slice(0, 400)}});
}})()"""


def test_notebook3_slider_redraws_the_figure(tmp_path):
    port, debug = _port(), _port()
    token = "stagesep-test"
    env = dict(os.environ)
    for var, rel in {"JUPYTER_CONFIG_DIR": ".build/jupyter/config",
                     "JUPYTER_DATA_DIR": ".build/jupyter/data",
                     "JUPYTER_RUNTIME_DIR": ".build/jupyter/runtime",
                     "IPYTHONDIR": ".build/ipython", "MPLCONFIGDIR": ".build/mpl"}.items():
        env.setdefault(var, str(ROOT / rel))
        Path(env[var]).mkdir(parents=True, exist_ok=True)
    # a copy of the notebook: JupyterLab's autosave must not write the edited cell back
    folder = tmp_path / "notebooks"
    folder.mkdir()
    shutil.copy(ROOT / "notebooks" / NOTEBOOK, folder / NOTEBOOK)
    lab = subprocess.Popen(
        [sys.executable, "-m", "jupyter", "lab", "--no-browser", f"--port={port}",
         "--ip=127.0.0.1", f"--IdentityProvider.token={token}", f"--notebook-dir={folder}",
         "--LabApp.expose_app_in_browser=True", "--ServerApp.open_browser=False",
         *(["--allow-root"] if os.geteuid() == 0 else [])],
        cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=open(tmp_path / "lab.log", "w"))
    browser = None
    try:
        _wait_http(f"http://127.0.0.1:{port}/api/status?token={token}", 120)
        browser = subprocess.Popen(
            [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
             f"--remote-debugging-port={debug}", f"--user-data-dir={tmp_path / 'chrome'}",
             "--window-size=1400,1000",
             f"http://127.0.0.1:{port}/lab/tree/{NOTEBOOK}?token={token}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        tabs = json.loads(_wait_http(f"http://127.0.0.1:{debug}/json", 60))
        page = Page(next(t for t in tabs if t["type"] == "page")["webSocketDebuggerUrl"])
        page.until("!!(window.jupyterapp && window.jupyterapp.shell.currentWidget && "
                   "window.jupyterapp.shell.currentWidget.sessionContext && "
                   "window.jupyterapp.shell.currentWidget.sessionContext.session && "
                   "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel)",
                   180, "the notebook and its kernel")
        explore = json.loads(page.js(_RUN))["explore"]
        before = json.loads(page.until(_explore_state(explore), 300, "the sliders and figure"))
        assert before["label"].strip() == "spacing (m)", before   # the study's unit (SI)
        x, y = before["x"], before["y"]
        for kind, dx in (("mousePressed", 0), ("mouseMoved", 40), ("mouseMoved", 90),
                         ("mouseReleased", 90)):
            page.call("Input.dispatchMouseEvent", type=kind, x=x + dx, y=y, button="left",
                      clickCount=1)
        after = json.loads(page.until(
            f"(() => {{ const s = {_explore_state(explore)}; if (!s) return ''; "
            f"return JSON.parse(s).src !== {json.dumps(before['src'])} ? s : ''; }})()",
            180, "the figure to redraw after the slider moved"))
        assert after["text"] != before["text"]      # the caption names the new spacing
    finally:
        if browser is not None:
            browser.terminate()
            browser.wait(30)
        lab.terminate()
        lab.wait(60)
