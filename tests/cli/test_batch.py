"""meshkit batch: counts and exit status, failures on stderr, the single-file commands' options,
usage errors."""

import json
import shutil

import meshkit as mk

from ..conftest import BUNDLED
from .test_info_convert import run_cli


def _folder(tmp_path):
    src = tmp_path / "in"
    (src / "sub").mkdir(parents=True)
    shutil.copy(BUNDLED / "bumpy_torus.obj", src / "torus.obj")
    shutil.copy(BUNDLED / "sphere_uv.obj", src / "sub" / "sphere.obj")
    (src / "sub" / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    return src


def test_batch_cli_counts_exit_status_and_manifest(tmp_path):
    src, out = _folder(tmp_path), tmp_path / "out"
    r = run_cli("batch", "simplify", src, "--out", out, "--faces", "200", "--samples", "0",
                "--placement", "midpoint", "--workers", "2", "--format", "ply")
    assert r.returncode == 1, r.stderr
    assert "3 files: 2 ok, 0 skipped (done before), 1 failed" in r.stdout
    assert r.stdout.count("\n") == 1
    fails = [ln for ln in r.stderr.splitlines() if ln.startswith("failed: ")]
    assert len(fails) == 1 and "bad.off" in fails[0] and "MeshIOError" in fails[0]
    assert "Traceback" not in r.stderr
    # the single-file options reached the operation: the budget and the output format
    for name in ("torus.ply", "sub/sphere.ply"):
        assert mk.read(out / name).n_faces == 200
    lines = [json.loads(x) for x in (out / "manifest.jsonl").read_text().splitlines()]
    assert sorted(x["status"] for x in lines) == ["error", "ok", "ok"]
    # rerun: the two finished files are skipped, the bad one is tried again
    r = run_cli("batch", "simplify", src, "--out", out, "--faces", "200", "--samples", "0",
                "--placement", "midpoint", "--workers", "2", "--format", "ply")
    assert r.returncode == 1 and "2 skipped" in r.stdout and "1 failed" in r.stdout


def test_batch_cli_all_ok_and_usage_errors(tmp_path):
    out = tmp_path / "o"
    r = run_cli("batch", "subdivide", BUNDLED / "cube_creases.obj", BUNDLED / "grid_open.obj",
                "--out", out, "--levels", "2", "--workers", "0")
    assert r.returncode == 0, r.stderr
    assert "2 files: 2 ok, 0 skipped (done before), 0 failed" in r.stdout
    assert mk.read(out / "cube_creases.obj").n_faces == 6 * 16
    assert "crease" in mk.read(out / "cube_creases.obj").edge_data
    for args, msg in [(("simplify", BUNDLED, "--out", out), "give --faces, --ratio"),
                      (("simplify", BUNDLED, "--out", out, "--ratio", "0.5", "--faces", "9"),
                       "not both"),
                      (("remesh", BUNDLED, "--out", out, "--timeout-per-file", "0"), "> 0"),
                      (("subdivide", BUNDLED, "--out", out, "--weights", "warren"),
                       "--scheme loop only"),
                      (("simplify", BUNDLED, "--ratio", "0.5"), "--out"),
                      (("smooth", BUNDLED, "--out", out), "invalid choice")]:
        r = run_cli("batch", *args)
        assert r.returncode == 2 and msg in r.stderr, (args, r.stderr)
    r = run_cli("batch", "info", tmp_path / "nothing*.obj", "--out", out)
    assert r.returncode == 1 and r.stderr.startswith("error: ") and "no file matches" in r.stderr


def test_batch_cli_checks_values_like_the_single_file_command(tmp_path):
    """A bad option value is bad usage before any file runs, with the single-file command's
    message (its flag name)."""
    out = tmp_path / "o"
    for op, flags in [("simplify", ("--ratio", "5")), ("simplify", ("--faces", "-3")),
                      ("simplify", ("--ratio", "0.5", "--min-quality", "2")),
                      ("remesh", ("--iterations", "-1")),
                      ("remesh", ("--feature-angle", "200")),
                      ("subdivide", ("--feature-angle", "0"))]:
        single = run_cli(op, BUNDLED / "grid_open.obj", tmp_path / "single.obj", *flags)
        r = run_cli("batch", op, BUNDLED, "--out", out, "--workers", "0", *flags)
        assert single.returncode == 2 and r.returncode == 2, (flags, r.stdout, r.stderr)
        err = single.stderr.strip().splitlines()[-1].split(": error: ", 1)[1]
        assert r.stderr.strip().splitlines()[-1].endswith(": error: " + err), r.stderr
        assert flags[-2] in err, err
        assert not out.exists()


def test_batch_cli_scheduler_and_missing_input_messages(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "o"
    for bad in ("foo", "tcp://host", "localhost:8786"):
        r = run_cli("batch", "info", BUNDLED / "grid_open.obj", "--out", out, "--scheduler", bad)
        assert r.returncode == 2, r.stderr
        assert "--scheduler" in r.stderr and "must be 'local' or tcp://host:port" in r.stderr
        assert "internal error" not in r.stderr
    # an unreachable scheduler (connecting times out): one clean line naming it
    code = ("import sys, distributed\n"
            "def refuse(*a, **k):\n"
            "    raise TimeoutError('Timed out trying to connect to tcp://10.9.9.9:8786 after "
            "30 s')\n"
            "distributed.Client = refuse\n"
            "from meshkit_cli.main import main\n"
            f"sys.exit(main(['batch', 'info', {str(BUNDLED / 'grid_open.obj')!r}, '--out', "
            f"{str(out)!r}, '--scheduler', 'tcp://10.9.9.9:8786']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith("error: cannot connect to the Dask scheduler tcp://10.9.9.9:8786: "
                               "Timed out"), r.stderr
    assert ": :" not in r.stderr and r.stderr.count("\n") == 1
    # a missing input path: "no such file or directory", not "unknown mesh format ''"
    r = run_cli("batch", "info", tmp_path / "nosuchdir", "--out", out, "--workers", "0")
    assert r.returncode == 1
    assert "nosuchdir: no such file or directory" in r.stderr, r.stderr
    assert "unknown mesh format" not in r.stderr
