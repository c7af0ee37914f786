import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railstab.cli import UsageError, main
from railstab.errors import InputError, LimitError, ParameterError
from railstab.parameters import parameter_info

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_critical_speed_json(capsys):
    status, out, _ = run(capsys, "critical-speed", "--json")
    assert status == 0
    data = json.loads(out)
    for key in (
        "model",
        "n_cars",
        "n_dof",
        "critical_speed_kmh",
        "frequency_hz",
        "damping_ratio",
        "dominant_dof",
        "eigensolves",
        "outcome",
        "railstab_version",
        "parameters",
    ):
        assert key in data, key
    assert data["model"] == "trainset" and data["n_cars"] == 10 and data["n_dof"] == 98
    assert 300 < data["critical_speed_kmh"] < 320 and data["dominant_dof"] == "t9.y"
    assert data["reading"] == "end_truck=own_yaw,conicity=coned"
    assert data["parameters"]["k_sy"] == 3.57e5


def test_critical_speed_options_change_the_physics(capsys):
    _, out, _ = run(capsys, "critical-speed", "--json", "--set", "C_jtf=0", "--set", "C_jtm=0")
    assert json.loads(out)["critical_speed_kmh"] < 270
    _, out, _ = run(capsys, "critical-speed", "--json", "--range", "50:250")
    data = json.loads(out)
    assert data["outcome"] == "stable" and data["critical_speed_kmh"] is None


def test_params_file(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text("C_jtf = 0.0\nC_jtm = 0.0\n")
    _, out, _ = run(capsys, "critical-speed", "--json", "--params", str(path))
    assert json.loads(out)["critical_speed_kmh"] < 270


def test_modes_json(capsys):
    status, out, _ = run(capsys, "modes", "--speed", "300", "--model", "vehicle", "--json")
    assert status == 0
    data = json.loads(out)
    assert len(data["eigenvalues"]) == 34 and all(len(pair) == 2 for pair in data["eigenvalues"])


def test_text_outputs(capsys):
    status, out, _ = run(capsys, "critical-speed", "--model", "vehicle")
    assert status == 0 and "km/h" in out
    status, out, _ = run(capsys, "params")
    assert status == 0 and "k_sy" in out and "N/m" in out
    assert json.loads(run(capsys, "params", "--json")[1])[0]["name"] == "m_c"


@pytest.mark.parametrize(
    "argv, words",
    [
        (["critical-speed", "--set", "foo=1"], "unknown parameter 'foo'"),
        (["critical-speed", "--set", "lam=abc"], "not a number"),
        (["critical-speed", "--set", "m_w=-5"], "'m_w'"),
        (["critical-speed", "--range", "300:100"], "--range"),
        (["critical-speed", "--range", "x"], "--range"),
        (["critical-speed", "--cars", "0"], "--cars"),
        (["critical-speed", "--cars", "two"], "--cars"),
        (["critical-speed", "--model", "tram"], "--model"),
        (["critical-speed", "--params", "/nonexistent.toml"], "cannot read"),
        (["modes"], "--speed"),
        (["modes", "--speed", "-5"], "--speed"),
        (["modes", "--speed", "nan"], "--speed"),
        (["modes", "--speed", "-inf"], "--speed"),
        (["frobnicate"], "invalid choice"),
        ([], "required"),
        # issue 16: exit 2 and one line, never a traceback
        (["critical-speed", "--set", "a=1e160"], "'a' = 1e+160"),
        (["critical-speed", "--set", "m_c=1e-300"], "'m_c'"),
        (["critical-speed", "--range", "50:1e12"], "limit is 1001 points"),
        (["critical-speed", "--range", "50:1e300"], "limit is 1001 points"),
        (["critical-speed", "--range", "-50:600"], "0 < LO < HI"),
        (["critical-speed", "--range", "1e-9:600"], "lowest speed"),
        (["critical-speed", "--model", "vehicle", "--cars", "7"], "--cars goes with --model trainset"),
        (["modes", "--model", "wheelset", "--cars", "1", "--speed", "100"], "--cars"),
        (["critical-speed", "--method", "fast"], "--method"),
        (["modes", "--speed", "1e9"], "highest speed"),
        (["reproduce", "--out", ""], "--out"),
        (["reproduce", "--out", "   "], "--out"),
        (["reproduce", "--workers", "0"], "--workers"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, words):
    status, out, err = run(capsys, *argv)
    assert status == 2
    assert words in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_console_script_runs_as_module():
    proc = subprocess.run(
        [sys.executable, "-m", "railstab", "critical-speed", "--set", "nope=1"], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_partial_params_file_notes_the_baseline_fill(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text("lam = 0.03\n")
    status, out, err = run(capsys, "critical-speed", "--json", "--params", str(path))
    assert status == 0 and json.loads(out)["parameters"]["lam"] == 0.03
    assert "note:" in err and "Table 2 values were used" in err and "m_c" in err


LIGHT_TRUCK = ["--set", "m_t=1e-6", "--set", "I_tz=1e-6", "--set", "I_tx=1e-6"]


@pytest.mark.parametrize("model", [["--model", "vehicle"], ["--cars", "2"]])
def test_text_output_shows_every_warning_of_the_result(capsys, model):
    """Issue 16, item 2: a nearly massless truck.  The JSON result says the
    mass matrix is nearly singular; the text output must say so too."""
    status, out, err = run(capsys, "critical-speed", "--json", *model, *LIGHT_TRUCK)
    assert status == 0
    result_warnings = json.loads(out)["warnings"]
    assert any("nearly singular" in w for w in result_warnings)
    status, out_text, err_text = run(capsys, "critical-speed", *model, *LIGHT_TRUCK)
    assert status == 0 and "km/h" in out_text
    for w in result_warnings:
        assert f"railstab: warning: {w}" in err_text
    # and the parameter outside its plausible range is named, in text and JSON mode alike
    for text in (err, err_text):
        assert "warning: parameter 'm_t' = 1e-06 kg is outside its plausible range" in text


def test_plausibility_warning_in_text_output(capsys):
    status, out, err = run(capsys, "critical-speed", "--model", "vehicle", "--set", "lam=0.6")
    assert status == 0 and "critical speed" in out
    assert "warning: parameter 'lam' = 0.6 is outside its plausible range 0 to 0.5" in err


def test_baseline_has_no_warning_lines(capsys):
    status, _, err = run(capsys, "critical-speed", "--model", "vehicle")
    assert status == 0 and err == ""


def test_method_option_reaches_the_search(capsys):
    _, out, _ = run(capsys, "critical-speed", "--json", "--model", "vehicle", "--method", "dense")
    dense = json.loads(out)
    assert dense["method"] == "dense"
    status, out, _ = run(capsys, "critical-speed", "--model", "vehicle", "--method", "dense")
    assert status == 0 and "dense method" in out


def test_negative_range_is_parsed_then_refused_by_validation(capsys):
    """``-50:600`` is a value of --range (argparse took it for an option)."""
    status, _, err = run(capsys, "critical-speed", "--range", "-50:600")
    assert status == 2 and "expected one argument" not in err and "'-50:600'" in err


def test_cars_is_the_trainsets_only(capsys):
    status, out, _ = run(capsys, "modes", "--model", "vehicle", "--speed", "100", "--json")
    assert status == 0 and json.loads(out)["n_dof"] == 17
    status, out, _ = run(capsys, "modes", "--cars", "2", "--speed", "100", "--json")
    assert status == 0 and json.loads(out)["n_cars"] == 2


def test_text_numbers_have_a_sensible_precision(capsys):
    status, out, _ = run(capsys, "modes", "--model", "wheelset", "--speed", "100")
    assert status == 0
    numbers = [tok for line in out.splitlines()[2:] for tok in line.split() if tok[0] in "-0123456789"]
    assert numbers and max(len(tok) for tok in numbers) <= 11, out


def test_params_lists_plausible_ranges(capsys):
    status, out, _ = run(capsys, "params")
    assert status == 0 and "plausible" in out.splitlines()[0]
    lam = next(line for line in out.splitlines() if line.startswith("lam "))
    assert "0 to 0.5" in lam
    r_0 = next(line for line in out.splitlines() if line.startswith("r_0 "))
    assert "0.15 to 0.7" in r_0
    rows = json.loads(run(capsys, "params", "--json")[1])
    assert next(r for r in rows if r["name"] == "r_0")["plausible"] == [0.15, 0.7]


def _railstab(*argv, env_extra=None, **kwargs):
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith(("LC_", "LANG", "PYTHONIO", "PYTHONUTF8"))}
    env.update(env_extra or {})
    return subprocess.run(
        [sys.executable, "-m", "railstab", *argv], capture_output=True, env=env, timeout=120, **kwargs
    )


@pytest.mark.parametrize(
    "env",
    [
        {"LANG": "C"},
        {"LC_ALL": "C"},
        {"LC_ALL": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0"},
        {"PYTHONIOENCODING": "ascii"},
        {"PYTHONIOENCODING": "latin-1"},
        {"LC_ALL": "C.UTF-8"},
    ],
)
@pytest.mark.slow
def test_params_under_any_locale(env):
    """Issue 16, item 6: never a UnicodeEncodeError part-way; UTF-8 where the
    output takes it, ASCII stand-ins ("lambda") where it does not."""
    proc = _railstab("params", env_extra=env)
    assert proc.returncode == 0, proc.stderr
    assert b"Traceback" not in proc.stderr and proc.stderr == b""
    lines = proc.stdout.splitlines()
    assert len(lines) == 1 + len(parameter_info())  # a header and every parameter
    lam = next(line for line in lines if line.startswith(b"lam "))
    assert lam.endswith("wheel conicity λ".encode()) or lam.endswith(b"wheel conicity lambda"), lam


def test_warnings_under_an_ascii_output():
    proc = _railstab("critical-speed", "--model", "vehicle", *LIGHT_TRUCK, env_extra={"PYTHONIOENCODING": "ascii"})
    assert proc.returncode == 0 and b"Traceback" not in proc.stderr
    assert b"warning: the mass matrix is nearly singular" in proc.stderr and b"M^-1" in proc.stderr


def test_write_error_is_one_line_and_status_1():
    """``params --json > /dev/full``: the write fails; one line, exit status 1."""
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "railstab", "params", "--json"], stdout=full, stderr=subprocess.PIPE, timeout=60
        )
    assert proc.returncode == 1
    lines = proc.stderr.decode().strip().splitlines()
    assert lines == ["railstab: error: cannot write the output: No space left on device"]


def test_a_library_bug_is_not_turned_into_a_usage_error(monkeypatch, capsys):
    """Only input errors are status 2: a plain ValueError from inside the
    library is a bug and must propagate."""
    import railstab.cli as cli

    def broken(*args, **kwargs):
        raise ValueError("an internal inconsistency")

    monkeypatch.setattr(cli, "critical_speed", broken)
    with pytest.raises(ValueError, match="internal inconsistency"):
        cli.main(["critical-speed", "--model", "vehicle"])


@pytest.mark.parametrize(
    "error", [ValueError("bad state"), RuntimeError("bad state"), np.linalg.LinAlgError("bad state"), KeyError("x")]
)
def test_no_library_exception_but_an_input_error_becomes_status_2(monkeypatch, error):
    """Issue 13, item 5: a ValueError, RuntimeError or LinAlgError from inside
    the library is not the user's input; main() lets it through."""
    import railstab.cli as cli

    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr(cli, "modes", broken)
    with pytest.raises(type(error)):
        cli.main(["modes", "--model", "wheelset", "--speed", "100"])


@pytest.mark.parametrize("error", [ParameterError, LimitError, InputError, UsageError])
def test_an_input_error_from_the_library_is_status_2(monkeypatch, capsys, error):
    import railstab.cli as cli

    def refuses(*args, **kwargs):
        raise error("parameter 'x' = 3 is not allowed: it must be < 2")

    monkeypatch.setattr(cli, "modes", refuses)
    status, out, err = run(capsys, "modes", "--model", "wheelset", "--speed", "100")
    assert status == 2 and out == ""
    assert err == "railstab: error: parameter 'x' = 3 is not allowed: it must be < 2\n"


def test_a_library_bug_exits_1_with_its_traceback():
    """The console script as a user runs it: a bug is shown as a bug (the
    traceback, status 1), not as a one-line usage error with status 2."""
    code = (
        "import sys, railstab.cli as cli\n"
        "def broken(*a, **k): raise RuntimeError('an internal inconsistency')\n"
        "cli.modes = broken\n"
        "sys.argv = ['railstab', 'modes', '--model', 'wheelset', '--speed', '100']\n"
        "cli.main_entry()\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert "Traceback" in proc.stderr and "RuntimeError: an internal inconsistency" in proc.stderr
    assert "railstab: error" not in proc.stderr


def test_ctrl_c_while_railstab_imports_is_one_line_and_130():
    """The console script's entry point (_railstab_cli, outside the package)
    catches an interrupt that arrives while numpy and scipy still import,
    before railstab.cli's own handler runs: one line, status 130, no
    traceback.  The interrupt is raised by the import itself, so the test
    does not race a real signal against the import."""
    code = (
        "import builtins, sys\n"
        "real = builtins.__import__\n"
        "def slow(name, *a, **k):\n"
        "    if name == 'railstab.cli': raise KeyboardInterrupt\n"
        "    return real(name, *a, **k)\n"
        "builtins.__import__ = slow\n"
        "import _railstab_cli\n"
        "_railstab_cli.main()\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 130
    assert proc.stderr == "railstab: interrupted: stopped by the user\n"


def test_console_script_is_the_interrupt_safe_entry_point():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert project["project"]["scripts"]["railstab"] == "_railstab_cli:main"
    assert "_railstab_cli" in project["tool"]["setuptools"]["py-modules"]
