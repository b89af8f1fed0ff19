"""The reports of the bundled examples, opened in a real browser (headless Chromium).

Chromium is driven through the DevTools protocol over ``--remote-debugging-pipe`` (JSON messages
separated by NUL bytes on file descriptors 3 and 4), so no Python package beyond the standard
library is needed. The browser is the outside check: it must load the page without a network,
run plotly.js and our init script without one console message of level error or warning and
without an uncaught exception, draw every chart (plotly's own SVG in each chart div), and show
the values the run wrote in summary.json. Screenshots are kept as test artefacts (path printed).

Chromium comes from the distribution (Debian ``chromium``; ``.ci/run`` installs it): when it is
missing this test fails, it does not skip.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from roadload.cli import main
from roadload.report._evaluation import KC_CURVES

KC_COLUMNS = [c[0] for c in KC_CURVES]

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TINY_STUDY = Path(__file__).parent / "data" / "report" / "tiny_study.toml"
TINY_WHEEL_LOADER = Path(__file__).parent / "data" / "report" / "tiny_wheel_loader.toml"
ARTIFACTS = Path(os.environ.get("ROADLOAD_ARTIFACTS", Path(tempfile.gettempdir()) / "roadload-artifacts")) / "report"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars", "--mute-audio", "--remote-debugging-pipe"]
LAPTOP = {"width": 1366, "height": 768}


def chromium_path() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.fail("Chromium is not installed (apt-get install chromium); the browser test needs it")


class Browser:
    """A minimal DevTools-protocol client over Chromium's pipe (one page, flattened session)."""

    def __init__(self, profile: Path) -> None:
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        high_r = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10)
        high_w = fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)

        def child_fds():
            os.dup2(high_r, 3)
            os.dup2(high_w, 4)

        self.proc = subprocess.Popen([chromium_path(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}"],
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, preexec_fn=child_fds, pass_fds=(3, 4))
        for fd in (to_child_r, from_child_w, high_r, high_w):
            os.close(fd)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []
        self.session = None
        target = self.call("Target.createTarget", {"url": "about:blank"}, session=False)["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                                 session=False)["sessionId"]

    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not select.select([self._from_child], [], [], remaining)[0]:
                raise TimeoutError("Chromium did not answer in time")
            chunk = os.read(self._from_child, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method: str, params: dict | None = None, session: bool = True, timeout: float = 30.0) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session and self.session:
            message["sessionId"] = self.session
        os.write(self._to_child, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, timeout: float = 30.0) -> dict:
        for event in self.events:
            if event.get("method") == method:
                return event
        deadline = time.monotonic() + timeout
        while True:
            event = self._read_message(deadline)
            self.events.append(event)
            if event.get("method") == method:
                return event

    def evaluate(self, expression: str):
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True})
        if "exceptionDetails" in result:
            raise RuntimeError(f"page script failed: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, path: Path, full_page: bool) -> None:
        params = {"format": "png"}
        if full_page:
            size = self.call("Page.getLayoutMetrics")["cssContentSize"]
            params.update(captureBeyondViewport=True,
                          clip={"x": 0, "y": 0, "width": size["width"], "height": size["height"], "scale": 1})
        path.write_bytes(base64.b64decode(self.call("Page.captureScreenshot", params, timeout=60)["data"]))

    def close(self) -> None:
        try:
            self.call("Browser.close", session=False, timeout=5)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_child)
        os.close(self._from_child)

    def problems(self) -> list[str]:
        """Console errors and warnings, uncaught exceptions, log errors and any network request."""
        found = []
        for event in self.events:
            method, params = event.get("method"), event.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "warning", "assert"):
                found.append(f"console.{params['type']}: " + " ".join(
                    str(a.get("value", a.get("description", ""))) for a in params.get("args", [])))
            elif method == "Runtime.exceptionThrown":
                found.append(f"exception: {params['exceptionDetails'].get('text')} "
                             f"{params['exceptionDetails'].get('exception', {}).get('description', '')}")
            elif method == "Log.entryAdded" and params["entry"].get("level") in ("error", "warning"):
                found.append(f"log {params['entry']['level']}: {params['entry'].get('text')}")
            elif method == "Network.requestWillBeSent":
                url = params["request"]["url"]
                if not url.startswith(("file:", "data:", "about:", "blob:")):
                    found.append(f"network request: {url}")
        return found


def open_report(page: Path, shots: str) -> tuple[Browser, dict]:
    """Open ``page`` at a laptop's screen size, wait for every chart, take two screenshots."""
    profile = Path(tempfile.mkdtemp(prefix="roadload-chromium-"))
    browser = Browser(profile)
    try:
        for domain in ("Runtime", "Log", "Page", "Network"):
            browser.call(f"{domain}.enable")
        browser.call("Emulation.setDeviceMetricsOverride", {**LAPTOP, "deviceScaleFactor": 1, "mobile": False})
        browser.call("Page.navigate", {"url": page.resolve().as_uri()})
        browser.wait_for("Page.loadEventFired", timeout=60)
        deadline = time.monotonic() + 30
        drawn = "[...document.querySelectorAll('div.plot')].every(p => p.querySelector('svg.main-svg'))"
        while not browser.evaluate(drawn) and time.monotonic() < deadline:
            time.sleep(0.2)
        state = browser.evaluate("""(() => {
          const plots = [...document.querySelectorAll('div.plot')];
          return {
            sections: [...document.querySelectorAll('main > section')].map(s => s.id),
            nav: [...document.querySelectorAll('nav a')].map(a => a.getAttribute('href')),
            plots: plots.map(p => p.id),
            drawn: plots.filter(p => p.classList.contains('js-plotly-plot') && p.querySelector('svg.main-svg')
                                     && p.getBoundingClientRect().height > 100).map(p => p.id),
            annotations: Object.fromEntries(plots.filter(p => p.layout).map(
                p => [p.id, (p.layout.annotations || []).map(a => a.text)])),
            traces: Object.fromEntries(plots.filter(p => p.data).map(p => [p.id, p.data.length])),
            scripts: [...document.querySelectorAll('script[src], link[href]')].map(e => e.src || e.href),
            width: document.documentElement.scrollWidth,
          };
        })()""")
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        browser.screenshot(ARTIFACTS / f"{shots}-laptop.png", full_page=False)
        browser.screenshot(ARTIFACTS / f"{shots}-full.png", full_page=True)
        state["hover"] = _hover(browser, state["plots"][0]) if state["plots"] else ""
        return browser, state
    except BaseException:
        browser.close()
        raise
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def _hover(browser: Browser, plot_id: str) -> str:
    """Move the mouse over the middle of a chart and return plotly's hover label text."""
    box = browser.evaluate(f"""(() => {{ const el = document.getElementById('{plot_id}');
        el.scrollIntoView(); const r = el.querySelector('.nsewdrag').getBoundingClientRect();
        return [r.left + r.width / 2, r.top + r.height / 2]; }})()""")
    browser.call("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": box[0], "y": box[1]})
    deadline = time.monotonic() + 5
    text = ""
    while time.monotonic() < deadline and not text:
        time.sleep(0.1)
        text = browser.evaluate(f"document.querySelector('#{plot_id} .hoverlayer').textContent")
    return text


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    base = tmp_path_factory.mktemp("browser")
    out = {}
    for name in ("belgian_block_wheel_center", "belgian_block_loads", "quarter_car_road", "macpherson_wheel_loads"):
        assert main(["run", str(EXAMPLES / f"{name}.toml"), "--out", str(base / name), "--quiet"]) == 0
        out[name] = base / name
    # the K&C section, from the bundled suspension model's curves added to a copy of a results folder
    # (the job schema has no suspension model yet); rebuilt by the command line
    from roadload import suspension

    kc = base / "with_kinematics"
    shutil.copytree(out["belgian_block_wheel_center"], kc)
    model = suspension.load(EXAMPLES / "models" / "front_double_wishbone.toml")
    suspension.kinematics(model, np.linspace(-0.08, 0.08, 17)).to_parquet(kc / "kinematics.parquet")
    assert main(["report", str(kc), "--quiet"]) == 0
    out["with_kinematics"] = kc
    # a tiny design study (DOE, two GA generations, some designs that cannot be assembled), serial;
    # the page opened is the one `roadload study` wrote when it ended
    study = base / "study"
    assert main(["study", str(TINY_STUDY), "--out", str(study), "--workers", "1", "--quiet"]) == 0
    out["study"] = study / "results"
    # the wheel loader as a job kind (the bundled example cut to two variants, one speed, 1.5 s)
    assert main(["run", str(TINY_WHEEL_LOADER), "--out", str(base / "wheel_loader"), "--quiet"]) == 0
    out["wheel_loader"] = base / "wheel_loader"
    return out


def _peak_text(summary: dict, group: str, channel: str) -> str:
    stats = summary["channels"][group][channel]
    value = stats["max"] if stats["max"] >= -stats["min"] else stats["min"]
    return f"peak {value:.4g}"


def _loads_plots(folder: Path) -> list[str]:
    """The suspension example's charts: every element's forces (one loads_<element>.parquet each),
    the moments of those that carry any (more than 1e-9 of the element's largest force; a ball
    joint's round-off is no moment), found from the Parquet files, not from the report."""
    from roadload.signals._readers import read_parquet

    plots = ["chart-input-time", "chart-input-psd", "chart-loads-wheel_center_displacement-wheel_center"]
    for key in json.loads((folder / "summary.json").read_text())["rainflow"]["channels"]:  # element.channel
        plots += [f"chart-rainflow-{key.replace('.', '-')}-{kind}" for kind in ("matrix", "from-to", "spectrum")]
    plots += [f"chart-kc-{c}" for c in KC_COLUMNS]
    for path in sorted(folder.glob("loads_*.parquet")):
        sig = read_parquet(path)
        if not np.any(sig.data != 0.0):  # idle over the record (the bump stop): named in a note, not drawn
            continue
        plots.append(f"chart-loads-{path.stem}")
        scale = max(float(np.max(np.abs(sig["magnitude"]))), 1.0)
        if any(np.max(np.abs(sig[m])) > 1e-9 * scale for m in ("mx", "my", "mz")):
            plots.append(f"chart-loads-{path.stem}-moments")
    return plots


def _study_plots(folder: Path) -> list[str]:
    """The study's charts: the objective and each constraint by generation (from convergence.csv's
    columns), one main-effects chart per output of the DOE (from summary.json)."""
    import pandas as pd

    convergence = pd.read_csv(folder / "convergence.csv")
    plots = [f"chart-study-objective-{c[5:]}" for c in convergence.columns if c.startswith("best_")]
    plots += [f"chart-study-constraint-{c}" for c in convergence.columns if c[:1] == "g" and c[1:].isdigit()]
    effects = json.loads((folder / "summary.json").read_text())["main_effects"]
    return plots + [f"chart-study-effects-{o}" for o in effects]


EXPECTED = {
    "belgian_block_wheel_center": {
        "sections": ["job", "input", "loads", "rainflow", "channels", "files"],
        "plots": ["chart-input-time", "chart-input-psd", "chart-loads-wheel_center_displacement-wheel_center",
                  "chart-rainflow-wheel_center_z-matrix", "chart-rainflow-wheel_center_z-from-to",
                  "chart-rainflow-wheel_center_z-spectrum"],
        "peaks": [("chart-loads-wheel_center_displacement-wheel_center", "wheel_center_displacement", c)
                  for c in ("wheel_center_x", "wheel_center_y", "wheel_center_z")]
        + [("chart-input-time", "conditioned", c) for c in ("wheel_center_ax", "wheel_center_ay", "wheel_center_az")],
    },
    "with_kinematics": {
        "sections": ["job", "input", "kc", "loads", "rainflow", "channels", "files"],
        "plots": ["chart-input-time", "chart-input-psd", "chart-loads-wheel_center_displacement-wheel_center",
                  "chart-rainflow-wheel_center_z-matrix", "chart-rainflow-wheel_center_z-from-to",
                  "chart-rainflow-wheel_center_z-spectrum"]
        + [f"chart-kc-{c}" for c in KC_COLUMNS],
        "peaks": [],
    },
    "belgian_block_loads": {
        "sections": ["job", "input", "kc", "loads", "peaks", "rainflow", "truth", "channels", "files"],
        "plots": _loads_plots,
        "peaks": [("chart-loads-loads_uca_outer", "loads_uca_outer", c) for c in ("fx", "fy", "fz", "magnitude")]
        + [("chart-loads-loads_lca_outer", "loads_lca_outer", c) for c in ("fx", "fy", "fz", "magnitude")],
        "first": ["chart-loads-wheel_center_displacement-wheel_center", "chart-loads-loads_uca_outer",
                  "chart-loads-loads_lca_outer"],
    },
    "study": {
        "sections": ["study", "convergence", "doe", "before-after", "failed", "files"],
        "plots": _study_plots,
        "peaks": [],
    },
    "macpherson_wheel_loads": {  # user story 3: member forces -> wheel loads, the condition number of J
        "sections": ["job", "loads", "kinetostatic", "rainflow", "channels", "files"],
        "plots": ["chart-loads-suspension_position", "chart-loads-member_forces", "chart-loads-member_forces-top_mount",
                  "chart-loads-wheel_loads", "chart-kinetostatic-condition", "chart-rainflow-fz-matrix",
                  "chart-rainflow-fz-from-to", "chart-rainflow-fz-spectrum"],
        "peaks": [("chart-loads-wheel_loads", "wheel_loads", c) for c in ("fx", "fy", "fz")],
    },
    "wheel_loader": {
        "sections": ["job", "ride", "modes", "stability", "channels", "files"],
        "plots": [f"chart-wheel_loader-aw-{axis}" for axis in ("x", "y", "z")],
        "peaks": [],
    },
    "quarter_car_road": {
        "sections": ["job", "input", "loads", "rainflow", "comfort", "channels", "files"],
        "plots": ["chart-input-time", "chart-input-psd", "chart-loads-response",
                  "chart-rainflow-tyre_force-matrix", "chart-rainflow-tyre_force-from-to",
                  "chart-rainflow-tyre_force-spectrum",
                  "chart-rainflow-suspension_travel-matrix", "chart-rainflow-suspension_travel-from-to",
                  "chart-rainflow-suspension_travel-spectrum",
                  "chart-comfort-running-rms"],
        "peaks": [("chart-loads-response", "response", c) for c in ("tyre_force", "suspension_travel",
                                                                    "body_acceleration")]
        + [("chart-input-time", "excitation", "road_z")],
    },
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_report_opens_in_chromium(examples, name, capsys):
    """Every section and chart is there and drawn, no console error, no network, peaks as in summary.json."""
    folder = examples[name]
    summary = json.loads((folder / "summary.json").read_text())
    browser, state = open_report(folder / "report.html", name)
    try:
        problems = browser.problems()
    finally:
        browser.close()
    with capsys.disabled():
        print(f"\nreport screenshots: {ARTIFACTS / (name + '-laptop.png')}, {ARTIFACTS / (name + '-full.png')}")
    assert problems == []
    assert state["scripts"] == []  # nothing loaded from outside the file
    expected = EXPECTED[name]
    assert state["sections"] == expected["sections"]
    assert state["nav"] == [f"#{s}" for s in expected["sections"]]
    plots = expected["plots"](folder) if callable(expected["plots"]) else expected["plots"]
    assert sorted(state["plots"]) == sorted(plots)
    if "first" in expected:  # [SuspensionLoadsMethod] figures 9-11 lead the load histories
        loads = [p for p in state["plots"] if p.startswith("chart-loads-")]
        assert loads[:len(expected["first"])] == expected["first"], loads
    assert sorted(state["drawn"]) == sorted(state["plots"]), "some charts were not drawn"
    assert state["width"] <= LAPTOP["width"], "the page scrolls sideways on a laptop screen"
    for plot, group, channel in expected["peaks"]:
        assert any(text.startswith(_peak_text(summary, group, channel)) for text in state["annotations"][plot]), \
            (plot, channel, state["annotations"][plot])
    assert state["hover"].strip(), "no hover label over the first chart"
    assert (ARTIFACTS / f"{name}-full.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def schedule_report(tmp_path_factory):
    """The bundled four-corner, three-lap example, run serially by the command line."""
    out = tmp_path_factory.mktemp("browser-schedule") / "four_corner_laps"
    assert main(["run", str(EXAMPLES / "four_corner_laps.toml"), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def batch_report(tmp_path_factory):
    """`roadload batch` of two single-lap jobs of the example's front-left corner, serially."""
    base = tmp_path_factory.mktemp("browser-batch")
    paths = []
    for lap in (1, 2):
        path = base / f"front_left_lap{lap}.toml"
        path.write_text(f"""name = "lap{lap}"
[source]
kind = "measurement"
file = "{(EXAMPLES / 'data' / 'laps' / f'belgian_block_lap{lap}.rsp').as_posix()}"
channels = {{ x = "fl_acc_x", y = "fl_acc_y", z = "fl_acc_z" }}
[model]
kind = "suspension"
file = "{(EXAMPLES / 'models' / 'front_double_wishbone.toml').as_posix()}"
bushings = false
[outputs]
rainflow = ["wheel_center_z"]
plots = false
""")
        paths.append(str(path))
    assert main(["batch", *paths, "--out", str(base / "batch"), "--workers", "1"]) == 0
    return base / "batch"


@pytest.mark.parametrize("which", ["schedule", "batch"])
def test_schedule_report_opens_in_chromium(schedule_report, batch_report, which, capsys):
    """The schedule's page and the batch's: their sections, a damage chart per channel and (four corners) the
    corners' chart drawn (ids from summary.json's damage block), no console error, no network, no sideways
    scrolling, the scaling and the worst laps shown."""
    folder = schedule_report if which == "schedule" else batch_report
    summary = json.loads((folder / "summary.json").read_text())
    browser, state = open_report(folder / "report.html", f"{which}_report")
    try:
        problems = browser.problems()
        text = browser.evaluate("document.body.innerText")
    finally:
        browser.close()
    with capsys.disabled():
        print(f"\nreport screenshots: {ARTIFACTS / (which + '_report-laptop.png')}")
    assert problems == []
    assert state["scripts"] == []
    sections = ["schedule", "damage", "corners", "peaks", "files"] if which == "schedule" else [
        "schedule", "damage", "peaks", "files"]
    assert state["sections"] == sections
    assert state["nav"] == [f"#{s}" for s in sections]
    channels = list(dict.fromkeys(c for per in summary["damage"].values() for c in per))
    from roadload.report._charts import chart_id

    expected = [chart_id("schedule", "damage", c) for c in channels] + [chart_id("schedule", "corners")] * (
        which == "schedule")
    assert sorted(state["plots"]) == sorted(expected)
    assert sorted(state["drawn"]) == sorted(state["plots"]), "some charts were not drawn"
    assert state["width"] <= LAPTOP["width"], "the page scrolls sideways on a laptop screen"
    assert state["hover"].strip(), "no hover label over the first chart"
    assert summary["schedule"]["scaling"]["statement"] in text
    for per in summary["damage"].values():
        for row in per.values():
            assert row["worst_lap"] in text
