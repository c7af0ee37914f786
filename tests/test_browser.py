"""The course as students meet it on Binder, tested in a real browser.

Binder builds its image with repo2docker from ``binder/``; there is no docker
engine here, so this module builds the same environment the way repo2docker's
Python build pack does it -- a virtual environment, ``pip install -r
binder/requirements.txt`` from the repository root, then ``binder/postBuild``
from the root with that environment first on PATH -- once per test session,
in a temporary directory, from a copy of the work tree (the copy also keeps
JupyterLab's autosave away from the committed notebooks, which hold no
outputs).

It then serves the copy with JupyterLab (and with Voila) on 127.0.0.1 with a
token, and drives Debian's chromium through Playwright's Python package:
Playwright's own browser downloads cannot work here, so it is launched with
``executable_path``. Every server start and every wait has a cap, and the
servers are torn down (their process group, then any kernel left behind)
whether the test passes or not.

Screenshots go to ``artifacts/browser/`` at the root of the repository
(git-ignored), with the servers' logs.

Environment:
  CI                    set (as CI does): a missing chromium or playwright
                        fails the tests instead of skipping them.
  RAILSTAB_CHROMIUM     the chromium executable (default /usr/bin/chromium).
  RAILSTAB_BINDER_VENV  keep the binder environment in this directory and
                        reuse it while binder/requirements.txt is unchanged
                        (for local runs; postBuild is run every time).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
ARTIFACTS = REPO / "artifacts" / "browser"
APP_NOTEBOOK = "notebooks/explorer.ipynb"

# The readout must show a speed; a slider moves by one step per key press.
READOUT_UNIT = "km/h"
MOVE_KEY = "ArrowRight"

# As known to work on this machine kind: without the background-networking
# flags chromium keeps trying to reach Google's hosts through a closed
# network. Playwright adds a new empty --user-data-dir of its own (it refuses
# one passed in args).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

# Caps, in seconds. The binder install downloads the JupyterLab stack (pip's
# cache makes it about a minute when the test extras were just installed).
INSTALL_TIMEOUT = 1200
POSTBUILD_TIMEOUT = 300
SERVER_START_TIMEOUT = 120
KERNEL_READY_TIMEOUT = 120
RUN_ALL_TIMEOUT = 600  # notebook 05 computes ten-car critical speeds
WIDGET_TIMEOUT = 300
CHANGE_TIMEOUT = 120  # one new critical speed and a redraw after a key press
VIEWPORT = {"width": 1400, "height": 1000}


def _in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def _unavailable(message: str) -> None:
    """Skip on a developer's machine; in CI the browser test must run."""
    if _in_ci():
        pytest.fail(f"{message} (CI is set, so this fails instead of skipping)", pytrace=False)
    pytest.skip(message)


def _report(request: pytest.FixtureRequest, message: str) -> None:
    """Print past pytest's capture, so CI logs show paths and timings."""
    capman = request.config.pluginmanager.getplugin("capturemanager")
    ctx = capman.global_and_fixture_disabled() if capman else contextlib.nullcontext()
    with ctx:
        print(f"\n[browser] {message}", flush=True)


# --------------------------------------------------------------------------
# The browser
# --------------------------------------------------------------------------


@pytest.fixture(scope="session")
def chromium_executable() -> str:
    # Playwright first, here, so that a missing one is reported before the
    # binder environment (which depends on this fixture) is built.
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as error:
        _unavailable(f"playwright is not importable ({error}): `pip install '.[test]'`")
    chosen = os.environ.get("RAILSTAB_CHROMIUM")
    # A chromium named explicitly is the only one tried.
    candidates = [chosen] if chosen else ["/usr/bin/chromium", shutil.which("chromium")]
    for path in candidates:
        if path and os.access(path, os.X_OK):
            return path
    where = f"RAILSTAB_CHROMIUM={chosen}" if chosen else "/usr/bin/chromium or on PATH"
    _unavailable(
        f"chromium not found ({where}): the browser test drives Debian's chromium "
        "(Playwright cannot download its own here); `apt-get install -y chromium`, as .ci/run does"
    )
    raise AssertionError("unreachable")


# Module scope, not session: while Playwright's sync API is started, its
# asyncio loop counts as running in the main thread, and asyncio.run() in any
# later test module would fail ("cannot be called from a running event loop").
@pytest.fixture(scope="module")
def browser(chromium_executable: str):
    from playwright.sync_api import sync_playwright  # checked by chromium_executable

    manager = sync_playwright().start()
    try:
        browser = manager.chromium.launch(
            executable_path=chromium_executable, args=CHROMIUM_ARGS, headless=True, timeout=60_000
        )
    except Exception as error:
        manager.stop()
        # A chromium that is there but cannot start is a real failure.
        pytest.fail(f"chromium at {chromium_executable} did not start through Playwright: {error}", pytrace=False)
    try:
        yield browser
    finally:
        with contextlib.suppress(Exception):
            browser.close()
        manager.stop()


@contextlib.contextmanager
def _page(browser, name: str, request: pytest.FixtureRequest):
    """A fresh context and page; on failure, a screenshot of the whole page."""
    context = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    context.add_init_script(INSTRUMENT)
    page = context.new_page()
    page.set_default_timeout(30_000)
    page.set_default_navigation_timeout(60_000)
    console: list[str] = []
    page.on("console", lambda msg: console.append(f"{msg.type}: {msg.text}") if msg.type == "error" else None)
    page.on("pageerror", lambda error: console.append(f"pageerror: {error}"))
    try:
        yield page
    except BaseException:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        shot = ARTIFACTS / f"{name}-failure.png"
        with contextlib.suppress(Exception):
            page.screenshot(path=str(shot), full_page=False, timeout=10_000)
            _report(request, f"failure screenshot: {shot}")
        if console:
            _report(request, f"{name}: browser console errors:\n  " + "\n  ".join(console[-20:]))
        raise
    finally:
        with contextlib.suppress(Exception):
            context.close()


# --------------------------------------------------------------------------
# The binder environment
# --------------------------------------------------------------------------


@dataclass
class BinderEnv:
    repo: Path  # the copy of the work tree that is served, like repo2docker's REPO_DIR
    venv: Path
    home: Path  # per-session Jupyter config, data, runtime and settings dirs
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def bin(self) -> Path:
        return self.venv / "bin"

    def environ(self) -> dict[str, str]:
        """The environment a Binder user's server has: the binder venv first
        on PATH, and nothing of the test runner's own venv or Jupyter setup."""
        env = {
            k: v
            for k, v in os.environ.items()
            if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "JUPYTER_PATH", "JUPYTER_CONFIG_PATH")
        }
        # No BLAS thread variables: tests/conftest.py sets them for the test
        # process, but a student's server has none, and railstab must be fast
        # without them (it limits BLAS threads itself).
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            env.pop(var, None)
        env["PATH"] = f"{self.bin}{os.pathsep}{env.get('PATH', '')}"
        for var, sub in [
            ("JUPYTER_CONFIG_DIR", "config"),
            ("JUPYTER_DATA_DIR", "data"),
            ("JUPYTER_RUNTIME_DIR", "runtime"),
            ("JUPYTERLAB_SETTINGS_DIR", "lab-settings"),
            ("JUPYTERLAB_WORKSPACES_DIR", "lab-workspaces"),
            ("IPYTHONDIR", "ipython"),
            ("MPLCONFIGDIR", "matplotlib"),
        ]:
            env[var] = str(self.home / sub)
        env["PYTHONUNBUFFERED"] = "1"
        return env


def _run_logged(cmd: list[str], *, cwd: Path, env: dict[str, str] | None, log: Path, timeout: float, what: str):
    with log.open("ab") as out:
        out.write(f"\n$ {' '.join(map(str, cmd))}\n".encode())
        out.flush()
        try:
            proc = subprocess.run(cmd, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT, timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{what} took over {timeout:.0f} s; log {log}:\n{_tail(log)}", pytrace=False)
    if proc.returncode != 0:
        pytest.fail(f"{what} failed (exit {proc.returncode}); log {log}:\n{_tail(log)}", pytrace=False)


def _tail(path: Path, lines: int = 40) -> str:
    try:
        text = path.read_text(errors="replace").splitlines()
    except OSError:
        return "(no log)"
    return "\n".join(line for line in text[-lines:] if "is ignored: it is neither a file nor a directory" not in line)


_COPY_IGNORE = shutil.ignore_patterns(
    ".git",
    ".venv",
    "artifacts",
    "__pycache__",
    "*.egg-info",
    "build",
    "dist",
    ".pytest_cache",
    ".ruff_cache",
    ".ipynb_checkpoints",
    "reproduce-out",
)


@pytest.fixture(scope="session")
def binder_env(
    chromium_executable: str, tmp_path_factory: pytest.TempPathFactory, request: pytest.FixtureRequest
) -> BinderEnv:
    # chromium_executable first: without a browser there is no point in the
    # minute-long install.
    root = tmp_path_factory.mktemp("binder")
    repo = root / "repo"
    shutil.copytree(REPO, repo, ignore=_COPY_IGNORE, symlinks=True)
    requirements = repo / "binder" / "requirements.txt"
    post_build = repo / "binder" / "postBuild"
    assert requirements.is_file(), "binder/requirements.txt is missing"
    log = root / "build.log"
    env = BinderEnv(repo=repo, venv=root / "venv", home=root / "home")

    reuse = os.environ.get("RAILSTAB_BINDER_VENV")
    if reuse:
        env.venv = Path(reuse).resolve()
    stamp = hashlib.sha256(requirements.read_bytes() + sys.version.encode()).hexdigest()
    stamp_file = env.venv / ".binder-requirements.sha256"

    started = time.monotonic()
    if not (reuse and stamp_file.is_file() and stamp_file.read_text() == stamp):
        shutil.rmtree(env.venv, ignore_errors=True)
        _run_logged(
            [sys.executable, "-m", "venv", str(env.venv)],
            cwd=repo,
            env=None,
            log=log,
            timeout=120,
            what="creating the binder venv",
        )
        # From the repository root, as repo2docker does: a relative path in
        # the requirements would be read relative to it.
        _run_logged(
            [
                str(env.bin / "python"),
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "-r",
                "binder/requirements.txt",
            ],
            cwd=repo,
            env=env.environ(),
            log=log,
            timeout=INSTALL_TIMEOUT,
            what="pip install -r binder/requirements.txt",
        )
        stamp_file.write_text(stamp)
    env.timings["requirements"] = time.monotonic() - started

    started = time.monotonic()
    if post_build.exists():
        # repo2docker runs it as a program, so it must be executable in git.
        assert os.access(post_build, os.X_OK), "binder/postBuild is not executable (git update-index --chmod=+x)"
        _run_logged(
            [str(post_build)], cwd=repo, env=env.environ(), log=log, timeout=POSTBUILD_TIMEOUT, what="binder/postBuild"
        )
    # railstab's dependencies are repeated in binder/requirements.txt (see
    # its comment): pip check catches them drifting from pyproject.toml.
    _run_logged(
        [str(env.bin / "python"), "-m", "pip", "check"],
        cwd=repo,
        env=env.environ(),
        log=log,
        timeout=120,
        what="pip check in the binder environment",
    )
    _run_logged(
        [str(env.bin / "python"), "-c", "import railstab, ipywidgets, ipympl, jupyterlab, voila"],
        cwd=root,
        env=env.environ(),
        log=log,
        timeout=120,
        what="importing railstab in the binder env",
    )
    env.timings["postBuild"] = time.monotonic() - started
    _report(
        request,
        f"binder env in {env.venv}: venv and requirements {env.timings['requirements']:.0f} s, "
        f"postBuild and checks {env.timings['postBuild']:.0f} s",
    )

    # JupyterLab's news and update notifications: the network is closed, and
    # their toast would sit on top of the notebook in the screenshots.
    settings = env.home / "lab-settings" / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True, exist_ok=True)
    (settings / "notification.jupyterlab-settings").write_text('{"fetchNews": "false", "checkForUpdates": false}\n')
    # Every cell in the page, not only those scrolled into view: the error
    # and MathJax checks read the whole notebook.
    tracker = env.home / "lab-settings" / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True, exist_ok=True)
    (tracker / "tracker.jupyterlab-settings").write_text('{"windowingMode": "none"}\n')
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return env


# --------------------------------------------------------------------------
# Servers
# --------------------------------------------------------------------------


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _stop(proc: subprocess.Popen, timeout: float = 20) -> None:
    """SIGTERM the server's process group (a Jupyter server then shuts its
    kernels down), SIGKILL it after a grace period, then kill any kernel that
    was in a session of its own and outlived the server."""
    try:
        import psutil

        descendants = psutil.Process(proc.pid).children(recursive=True) if proc.poll() is None else []
    except Exception:  # psutil missing, or the process is already gone
        descendants = []
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    for child in descendants:
        with contextlib.suppress(Exception):
            child.kill()


@dataclass
class Server:
    url: str  # base URL, ending in "/"
    token: str
    log: Path


@contextlib.contextmanager
def _serve(
    cmd: list[str], *, env: BinderEnv, name: str, port: int, token: str, ready_path: str, any_answer: bool = False
) -> Iterator[Server]:
    log = env.home.parent / f"{name}.log"
    base = f"http://127.0.0.1:{port}/"
    out = log.open("wb")
    proc = subprocess.Popen(
        cmd,
        cwd=env.repo,
        env=env.environ(),
        stdout=out,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        start_new_session=True,  # its own process group, to kill it whole
    )
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while True:
            if proc.poll() is not None:
                pytest.fail(f"{name} exited with {proc.returncode} on start; log {log}:\n{_tail(log)}", pytrace=False)
            try:
                with urllib.request.urlopen(f"{base}{ready_path}?token={token}", timeout=5) as response:
                    if response.status == 200:
                        break
            except urllib.error.HTTPError as error:
                if any_answer:
                    break  # any answer at all: the server is up
                if error.code != 404:
                    pytest.fail(
                        f"{name}: {base}{ready_path} answered {error.code}; log {log}:\n{_tail(log)}", pytrace=False
                    )
            except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
                pass
            if time.monotonic() > deadline:
                pytest.fail(
                    f"{name} did not answer within {SERVER_START_TIMEOUT} s; log {log}:\n{_tail(log)}", pytrace=False
                )
            time.sleep(0.5)
        yield Server(url=base, token=token, log=log)
    finally:
        _stop(proc)
        out.close()
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(OSError):
            shutil.copyfile(log, ARTIFACTS / log.name)


def _root_flag() -> list[str]:
    # CI runs as root; Jupyter refuses to start as root without it.
    return ["--allow-root"] if os.geteuid() == 0 else []


@pytest.fixture(scope="module")
def lab(binder_env: BinderEnv) -> Iterator[Server]:
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [
        str(binder_env.bin / "jupyter"),
        "lab",
        "--no-browser",
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0",
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={binder_env.repo}",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        *_root_flag(),
    ]
    with _serve(cmd, env=binder_env, name="jupyterlab", port=port, token=token, ready_path="api/status") as server:
        yield server


@pytest.fixture
def voila(binder_env: BinderEnv) -> Iterator[Server]:
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [
        str(binder_env.bin / "voila"),
        APP_NOTEBOOK,
        "--no-browser",
        "--Voila.ip=127.0.0.1",
        f"--port={port}",
        f"--token={token}",
    ]
    # Voila executes the notebook on the page request: the ready check asks
    # for a page that does not exist, and any answer means the server is up.
    with _serve(
        cmd, env=binder_env, name="voila", port=port, token=token, ready_path="railstab-ready-probe", any_answer=True
    ) as server:
        yield server


# --------------------------------------------------------------------------
# --------------------------------------------------------------------------
# The explorer in the page: instrumentation, slider moves, timings
# --------------------------------------------------------------------------

# Installed in every page before its scripts run: the time of every key
# press, and of every image drawn onto a canvas of an explorer (ipympl puts
# each new frame of the figure on its canvas with drawImage).
INSTRUMENT = """
window.__rs = {keys: [], draws: [], readout: [], status: []};
document.addEventListener('keydown', () => window.__rs.keys.push(performance.now()), true);
const __rsDraw = CanvasRenderingContext2D.prototype.drawImage;
CanvasRenderingContext2D.prototype.drawImage = function (...args) {
    if (this.canvas && this.canvas.closest && this.canvas.closest('.railstab-explorer')) {
        window.__rs.draws.push(performance.now());
    }
    return __rsDraw.apply(this, args);
};
"""

# Started on one explorer: every change of its readout and status text, and
# every new figure image (the inline back-end replaces an <img>).
OBSERVE = """(root) => {
    const rs = window.__rs;
    for (const k of ['readout', 'status', 'draws']) rs[k].length = 0;
    const text = (el) => (el.innerText || el.textContent).replace(/\\s+/g, ' ').trim();
    const watch = (el, list) => new MutationObserver(() => list.push([performance.now(), text(el)]))
        .observe(el, {subtree: true, childList: true, characterData: true, attributes: true});
    watch(root.querySelector('.railstab-readout'), rs.readout);
    watch(root.querySelector('.railstab-status'), rs.status);
    new MutationObserver((records) => {
        const image = (n) => n.nodeName === 'IMG' || (n.querySelector && n.querySelector('img'));
        if (records.some(r => [...r.addedNodes].some(image)
                           || (r.type === 'attributes' && r.target.nodeName === 'IMG'))) {
            rs.draws.push(performance.now());
        }
    }).observe(root, {subtree: true, childList: true, attributes: true, attributeFilter: ['src']});
    return text(root.querySelector('.railstab-readout'));
}"""

SLIDERS = {"lam": re.compile(r"conicity|λ", re.IGNORECASE), "C_jt": re.compile(r"^C_jt\b")}
MOVES = 5
GOALS_S = {"busy": 0.1, "readout": 0.5, "redraw": 1.0}
QUIET_S = 1.2  # no new frame for this long after the readout and the locus: the redraws are over


def _explorers(scope):
    return scope.locator(".railstab-explorer")


def _slider(explorer, pattern):
    label = explorer.page.locator(".widget-label", has_text=pattern)
    return explorer.locator(".widget-slider").filter(has=label).first


def _wait_until(predicate, timeout: float, what: str, interval: float = 0.5):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"{what}: not within {timeout:.0f} s")
        time.sleep(interval)


def _wait_ready(explorer) -> str:
    """Wait for the explorer's readout and first frame; returns the readout."""
    explorer.wait_for(state="visible", timeout=WIDGET_TIMEOUT * 1000)
    readout = explorer.locator(".railstab-readout")
    _wait_until(lambda: READOUT_UNIT in readout.inner_text(), 120, "the explorer's readout")
    figure = explorer.locator(".jupyter-matplotlib-canvas-div canvas, .widget-output img").first
    figure.wait_for(state="visible", timeout=60_000)
    return readout.inner_text()


def _move(page, explorer, pattern, what: str) -> dict[str, float]:
    """One key press on a slider; the seconds from the press to the busy
    sign, to the new readout, to the last frame of the figure."""
    slider = _slider(explorer, pattern)
    handle = slider.locator(".noUi-handle, input[type=range]").first
    value = slider.locator(".widget-readout").first
    before_value = value.inner_text()
    before = page.evaluate("() => window.__rs.readout.length ? window.__rs.readout.at(-1)[1] : null")
    before = before or explorer.locator(".railstab-readout").evaluate(
        "(el) => (el.innerText || el.textContent).replace(/\\s+/g, ' ').trim()"
    )
    page.evaluate("() => { for (const k of ['readout', 'status', 'draws', 'keys']) window.__rs[k].length = 0; }")
    handle.focus()
    page.keyboard.press(MOVE_KEY)
    _wait_until(lambda: value.inner_text() != before_value, 10, f"{what}: the slider moving", interval=0.05)

    def answered():
        events = page.evaluate("() => window.__rs.readout")
        return any("computing" not in t and t != before and READOUT_UNIT in t for _, t in events)

    _wait_until(answered, CHANGE_TIMEOUT, f"{what}: the readout changing", interval=0.05)

    def settled():
        rs = page.evaluate("() => window.__rs")
        status_busy = bool(rs["status"]) and "computing" in rs["status"][-1][1]
        last = max([rs["keys"][0], *rs["draws"]])
        now = page.evaluate("() => performance.now()")
        return not status_busy and bool(rs["draws"]) and (now - last) / 1000 > QUIET_S

    _wait_until(settled, CHANGE_TIMEOUT, f"{what}: the figure redrawing", interval=0.1)
    rs = page.evaluate("() => window.__rs")
    key = rs["keys"][0]
    busy = [t for t, text in rs["readout"] if "computing" in text]
    new = [t for t, text in rs["readout"] if "computing" not in text and text != before]
    assert busy, f"{what}: no busy sign ('computing…') in the readout; it went {before!r} -> {new!r}"
    assert busy[0] < new[0], f"{what}: the readout changed before the busy sign appeared"
    return {
        "busy": (busy[0] - key) / 1000,
        "readout": (new[0] - key) / 1000,
        "redraw": (max(rs["draws"]) - key) / 1000,
        "value": value.inner_text(),
        "frames_s": [round((t - key) / 1000, 3) for t in rs["draws"]],
        "status_s": [[round((t - key) / 1000, 3), text] for t, text in rs["status"]],
    }


def _median(values: list[float]) -> float:
    ordered = sorted(values)
    n = len(ordered)
    return ordered[n // 2] if n % 2 else 0.5 * (ordered[n // 2 - 1] + ordered[n // 2])


def _measure(page, explorer, app: str, request: pytest.FixtureRequest) -> dict:
    """MOVES moves of each slider of SLIDERS; medians against the goals."""
    page.evaluate(OBSERVE, explorer.element_handle())
    out: dict = {}
    for name, pattern in SLIDERS.items():
        moves = [_move(page, explorer, pattern, f"{app} {name} move {i + 1}") for i in range(MOVES)]
        medians = {k: _median([m[k] for m in moves]) for k in GOALS_S}
        out[name] = {"moves": moves, "median_s": medians, "goal_s": GOALS_S}
        _report(
            request,
            f"{app} {name}: median busy {medians['busy']:.3f} s, readout {medians['readout']:.3f} s, "
            f"last redraw {medians['redraw']:.3f} s over {MOVES} moves (goals "
            + ", ".join(f"{GOALS_S[k]} s" for k in GOALS_S)
            + ")",
        )
    _write_timings(app, out)
    return out


def _write_timings(app: str, timings: dict) -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / "timings.json"
    data = {}
    with contextlib.suppress(OSError, ValueError):
        data = json.loads(path.read_text())
    data[app] = {
        **timings,
        "setup": {
            "viewport": VIEWPORT,
            "cores": os.cpu_count(),
            "blas_variables_for_servers": "none (removed)",
            "move": f"one {MOVE_KEY} key press on the focused slider handle",
        },
    }
    path.write_text(json.dumps(data, indent=2) + "\n")


def _check_fit(explorer, what: str) -> dict:
    """The figure is not wider than the output area that holds it, and no
    button label is cut."""
    sizes = explorer.evaluate(
        """(root) => {
            const out = root.closest('.jp-OutputArea-output') || root.parentElement;
            // every panel: the figure is the box around all their images
            const boxes = [...root.querySelectorAll('.jupyter-matplotlib-canvas-div canvas, .widget-output img')]
                .map(e => e.getBoundingClientRect());
            const o = out.getBoundingClientRect();
            const f = {left: Math.min(...boxes.map(b => b.left)), right: Math.max(...boxes.map(b => b.right))};
            f.width = f.right - f.left;
            const cut = [...root.querySelectorAll('button')]
                .filter(b => b.offsetParent !== null && b.scrollWidth > b.clientWidth + 1)
                .map(b => b.innerText);
            return {output_left: o.left, output_right: o.right, figure_left: f.left, figure_right: f.right,
                    figure_width: f.width, output_width: o.width, cut_buttons: cut};
        }"""
    )
    assert (
        sizes["figure_right"] <= sizes["output_right"] + 0.5 and sizes["figure_left"] >= sizes["output_left"] - 0.5
    ), (
        f"{what}: the explorer's figure ({sizes['figure_width']:.0f} px) is wider than its output area "
        f"({sizes['output_width']:.0f} px): {sizes}"
    )
    assert not sizes["cut_buttons"], f"{what}: button labels cut: {sizes['cut_buttons']}"
    return sizes


# --------------------------------------------------------------------------
# JupyterLab: every notebook with Run All
# --------------------------------------------------------------------------


ACTIVE_PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"
NOTEBOOKS = sorted(p.relative_to(REPO).as_posix() for p in (REPO / "notebooks").glob("*.ipynb"))

# An error output: JupyterLab renders errors as stderr; a traceback, or a
# line "SomethingError: ..." (a warning on stderr is not an error).
ERRORS_JS = f"""() => [...document.querySelectorAll('{ACTIVE_PANEL} .jp-OutputArea-output')]
    .map(e => e.innerText || e.textContent)
    .filter(t => /Traceback|^\\s*\\w*(Error|Exception)\\b.*:/m.test(t))
    .map(t => t.slice(-1500))"""
MATHJAX_ERRORS_JS = f"""() => {{
    const panel = document.querySelector('{ACTIVE_PANEL}');
    const bad = [...panel.querySelectorAll('mjx-merror, .MathJax_Error, merror, [data-mjx-error]')]
        .map(e => (e.getAttribute('data-mjx-error') || e.textContent).slice(0, 200));
    const text = panel.innerText.match(/Math input error[^\\n]*/g) || [];
    return [...bad, ...text];
}}"""


def _code_prompts(page) -> list[str]:
    return page.evaluate(
        f"() => [...document.querySelectorAll('{ACTIVE_PANEL} .jp-CodeCell .jp-InputPrompt')]"
        ".map(e => e.textContent.trim())"
    )


def _open_sidebar(page) -> None:
    """The file browser open in the left sidebar, as a student has it."""
    tab = page.locator(".jp-SideBar.jp-mod-left .lm-TabBar-tab[data-id='filebrowser']").first
    if tab.count() and "lm-mod-current" not in (tab.get_attribute("class") or ""):
        tab.click()
    page.locator("#filebrowser").wait_for(state="visible", timeout=30_000)


def _run_all(page, notebook: str) -> None:
    page.locator(".jp-StatusBar-TextItem", has_text="| Idle").first.wait_for(timeout=KERNEL_READY_TIMEOUT * 1000)
    # as a student would: the menu Run > Run All Cells
    page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
    page.locator(".lm-Menu-itemLabel").get_by_text("Run All Cells", exact=True).click()
    done_polls: list[bool] = []

    def finished():
        if page.evaluate(ERRORS_JS):
            return "error"
        # every code cell numbered, the kernel idle and the toolbar's
        # execution indicator (the cells still scheduled) idle -- twice in a
        # row, since the kernel is idle for a moment between two cells
        prompts = _code_prompts(page)
        kernel_idle = page.locator(".jp-StatusBar-TextItem", has_text="| Idle").count() > 0
        indicator = page.locator(f"{ACTIVE_PANEL} .jp-Notebook-ExecutionIndicator").first
        cells_idle = indicator.get_attribute("data-status") == "idle"
        numbered = bool(prompts) and all(re.fullmatch(r"\[\d+\]:", p) for p in prompts)
        done_polls.append(kernel_idle and cells_idle and numbered)
        return "done" if done_polls[-2:] == [True, True] else None

    _wait_until(finished, RUN_ALL_TIMEOUT, f"{notebook}: Run All Cells finishing", interval=0.5)


def _shut_down_kernels(server: Server) -> None:
    """Free the cores for the next notebook."""
    with contextlib.suppress(Exception):
        with urllib.request.urlopen(f"{server.url}api/kernels?token={server.token}", timeout=10) as response:
            kernels = json.loads(response.read())
        for kernel in kernels:
            request = urllib.request.Request(
                f"{server.url}api/kernels/{kernel['id']}?token={server.token}", method="DELETE"
            )
            urllib.request.urlopen(request, timeout=20).close()


def test_every_notebook_runs_clean_in_jupyterlab(binder_env, lab, browser, request):
    """Run All in JupyterLab for every notebook: no error output, no MathJax
    error; a screenshot of each; the explorers fit their output areas; the
    ten-car explorer's timings."""
    assert NOTEBOOKS, "no notebooks found"
    failures: list[str] = []
    for notebook in NOTEBOOKS:
        started = time.monotonic()
        name = Path(notebook).stem
        with _page(browser, f"lab-{name}", request) as page:
            # reset: a fresh workspace, not the tabs (and kernels) of the last notebook
            page.goto(f"{lab.url}lab/tree/{notebook}?reset&token={lab.token}")
            panel = page.locator(ACTIVE_PANEL)
            panel.locator(".jp-Notebook").wait_for(state="visible", timeout=120_000)
            _open_sidebar(page)
            try:
                _run_all(page, notebook)
            except AssertionError as error:
                failures.append(f"{notebook}: {error}")
            errors = page.evaluate(ERRORS_JS)
            if errors:
                failures.append(f"{notebook} has error output:\n" + "\n---\n".join(errors))
            math = page.evaluate(MATHJAX_ERRORS_JS)
            if math:
                failures.append(f"{notebook} has MathJax errors: {math}")
            page.screenshot(path=str(ARTIFACTS / f"lab-{name}.png"), full_page=False)
            explorers = _explorers(panel)
            for i in range(explorers.count()):
                explorer = explorers.nth(i)
                explorer.scroll_into_view_if_needed()
                _wait_ready(explorer)
                time.sleep(0.5)
                try:
                    sizes = _check_fit(explorer, f"{notebook} explorer {i + 1}")
                    _report(
                        request,
                        f"{notebook}: explorer {i + 1} figure {sizes['figure_width']:.0f} px "
                        f"in an output area of {sizes['output_width']:.0f} px",
                    )
                except AssertionError as error:
                    failures.append(str(error))
                explorer.screenshot(path=str(ARTIFACTS / f"lab-{name}-explorer-{i + 1}.png"))
                if notebook == APP_NOTEBOOK:
                    _measure(page, explorer, "jupyterlab", request)
                    page.screenshot(path=str(ARTIFACTS / "lab-explorer-page.png"), full_page=False)
        _shut_down_kernels(lab)
        _report(request, f"{notebook}: {time.monotonic() - started:.0f} s in JupyterLab")
    assert not failures, "\n\n".join(failures)


# --------------------------------------------------------------------------
# Voila
# --------------------------------------------------------------------------


def test_explorer_as_voila_app(binder_env, voila, browser, request):
    """`voila notebooks/explorer.ipynb`: the app loads and fits; timings."""
    assert (binder_env.repo / APP_NOTEBOOK).is_file(), f"{APP_NOTEBOOK} is missing"
    started = time.monotonic()
    with _page(browser, "voila", request) as page:
        page.goto(f"{voila.url}?token={voila.token}")
        explorer = _explorers(page.locator("body")).first
        _wait_ready(explorer)
        time.sleep(0.5)
        _check_fit(explorer, "voila")
        _measure(page, explorer, "voila", request)
        page.screenshot(path=str(ARTIFACTS / "voila-page.png"))
        errors = page.evaluate(
            "() => [...document.querySelectorAll('.jp-OutputArea-output')].map(e => e.textContent)"
            ".filter(t => /Traceback/.test(t))"
        )
        assert not errors, "the Voila app shows errors:\n" + "\n---\n".join(errors)
    _report(request, f"voila: browser test {time.monotonic() - started:.0f} s")


def test_binder_voila_badge_url(binder_env, lab, browser, request):
    """The README's app badge opens /voila/render/<explorer> on the Binder
    server itself (voila's server extension): it must render the explorer."""
    assert (binder_env.repo / APP_NOTEBOOK).is_file(), f"{APP_NOTEBOOK} is missing"
    started = time.monotonic()
    with _page(browser, "binder-voila", request) as page:
        page.goto(f"{lab.url}voila/render/{APP_NOTEBOOK}?token={lab.token}")
        explorer = _explorers(page.locator("body")).first
        _wait_ready(explorer)
        time.sleep(1.0)  # the canvas's first image arrives after the element
        _check_fit(explorer, "binder-voila")
        page.screenshot(path=str(ARTIFACTS / "binder-voila-page.png"))
    _shut_down_kernels(lab)
    _report(request, f"binder-voila: browser test {time.monotonic() - started:.0f} s")
