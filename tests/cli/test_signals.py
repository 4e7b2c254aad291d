"""SIGINT and SIGTERM to a long `meshkit subdivide` that writes a large file: exit 130 / 143,
one error line, and neither the output nor the hidden temporary file is left behind, whether
the signal arrives during the subdivision or while the ~70 MB output is being written."""

import os
import signal
import subprocess
import sys
import time

import pytest

import meshkit as mk
from meshkit import shapes


@pytest.fixture(scope="module")
def big_input(tmp_path_factory):
    p = tmp_path_factory.mktemp("sig") / "ico4.obj"
    mk.write(shapes.icosphere(4), p)   # Loop x4: 1.3 M triangles, about 70 MB of OBJ
    return p


@pytest.mark.parametrize("phase", ["work", "write"])
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_leaves_nothing_behind(big_input, tmp_path, sig, code, phase):
    out = tmp_path / "out.obj"
    proc = subprocess.Popen([sys.executable, "-m", "meshkit_cli.main", "subdivide",
                             str(big_input), str(out), "--scheme", "loop", "--levels", "4"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    sent = False
    while proc.poll() is None and time.monotonic() < deadline:
        names = os.listdir(tmp_path)
        writing = any(n.endswith(".tmp") for n in names)
        if phase == "write" and writing:
            proc.send_signal(sig)
            sent = True
            break
        if phase == "work" and not writing and time.monotonic() > deadline - 118:
            # 2 s in: the command has imported meshkit and is reading or subdividing
            proc.send_signal(sig)
            sent = True
            break
        time.sleep(0.001)
    stdout, stderr = proc.communicate(timeout=120)
    assert sent, f"the command ended before the signal could be sent ({stderr})"
    assert proc.returncode == code, stderr
    assert stderr.startswith("error: ") and stderr.count("\n") == 1, stderr
    assert "Traceback" not in stderr
    assert os.listdir(tmp_path) == []
