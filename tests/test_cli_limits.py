"""Every limit of the command line: refused with exit status 2 and one line
that names the limit (docs/edge-cases.md lists them)."""

import json

import pytest

import railstab.cli as cli
from railstab.cli import main
from railstab.parameters import MAX_FILE_BYTES


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def refused(capsys, argv, words):
    status, out, err = run(capsys, *argv)
    assert status == 2, (argv, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)
    return err


def test_cars_limit(capsys):
    refused(capsys, ["critical-speed", "--cars", str(cli.MAX_CARS + 1)], [f"the limit is {cli.MAX_CARS} cars"])
    refused(capsys, ["critical-speed", "--cars", "100000"], ["--cars 100000", "limit"])
    refused(capsys, ["reproduce", "--cars", str(cli.MAX_CARS + 1)], ["limit"])


def test_cars_limit_follows_the_library():
    import railstab.models as models

    assert cli.MAX_CARS == models.MAX_CARS == 300


def test_workers_limit_is_the_cores(capsys):
    limit = cli.max_workers()
    refused(capsys, ["reproduce", "--workers", str(limit + 1)], [f"the limit is the {limit} cores"])
    refused(capsys, ["reproduce", "--workers", "0"], ["at least 1"])


def test_grid_points_limit(capsys):
    refused(capsys, ["critical-speed", "--range", "50:1e12"], ["limit is 1001 points"])
    # just inside the grid limit, a speed above the highest allowed is still refused by its own limit
    refused(capsys, ["critical-speed", "--range", "50:100001"], ["highest speed", "100000"])


def test_speed_limits(capsys):
    refused(capsys, ["modes", "--speed", "1e6"], ["highest speed allowed is 100000 km/h"])
    refused(capsys, ["modes", "--speed", "1e-3"], ["lowest speed allowed is 0.01 km/h"])
    refused(capsys, ["critical-speed", "--range", "0.001:600"], ["lowest speed"])


def test_speeds_at_the_limits_work(capsys):
    status, out, _ = run(capsys, "modes", "--model", "wheelset", "--speed", str(cli.MIN_SPEED_KMH), "--json")
    assert status == 0 and len(json.loads(out)["eigenvalues"]) == 4
    status, out, _ = run(capsys, "modes", "--model", "wheelset", "--speed", str(cli.MAX_SPEED_KMH), "--json")
    assert status == 0


def test_parameter_file_size_limit(tmp_path, capsys):
    big = tmp_path / "big.toml"
    big.write_text("# padding\n" * (MAX_FILE_BYTES // 10 + 1))
    refused(capsys, ["critical-speed", "--params", str(big)], ["larger than the limit of 1048576 bytes"])
    refused(capsys, ["critical-speed", "--params", "/dev/zero"], ["larger than the limit"])


def test_a_file_just_under_the_size_limit_is_read(tmp_path, capsys):
    path = tmp_path / "padded.toml"
    text = "lam = 0.03\n"
    path.write_text(text + "#" * (MAX_FILE_BYTES - len(text) - 1) + "\n")
    assert path.stat().st_size == MAX_FILE_BYTES
    status, out, _ = run(capsys, "critical-speed", "--model", "wheelset", "--params", str(path), "--json")
    assert status == 0 and json.loads(out)["parameters"]["lam"] == 0.03


@pytest.mark.parametrize(
    "text, words",
    [
        ("a = 1" + "0" * 400 + "\n", ["integer of 401 digits", "'a'"]),
        ("lam = " + "[" * 5000 + "]" * 5000 + "\n", ["nested too deeply"]),
        ("lam = [1.0]\n", ["'lam'", "array"]),
        ("lam = 1e400\n", ["'lam'", "inf", "finite"]),
        ("lam = nan\n", ["'lam'", "finite"]),
        ("lam = true\n", ["'lam'", "not a number"]),
        ("lam = 1979-05-27\n", ["'lam'", "not a number"]),
        ("a = 1e160\n", ["'a'", "<= 1e+20"]),
    ],
)
def test_hostile_parameter_files(tmp_path, capsys, text, words):
    path = tmp_path / "p.toml"
    path.write_text(text)
    refused(capsys, ["critical-speed", "--params", str(path)], ["p.toml", *words])


def test_binary_parameter_file(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_bytes(b"lam = 0.03\n\xff\xfe\x00")
    refused(capsys, ["critical-speed", "--params", str(path)], ["not UTF-8"])


@pytest.mark.parametrize("path", ["", ".", "/", "/nonexistent/dir/p.toml", "/proc/self/mem"])
def test_odd_parameter_paths(capsys, path):
    refused(capsys, ["critical-speed", "--params", path], ["parameter file"])
