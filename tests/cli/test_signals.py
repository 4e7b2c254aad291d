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


def _run_and_signal(big_input, out_dir, sig, phase):
    out = out_dir / "out.obj"
    proc = subprocess.Popen([sys.executable, "-m", "meshkit_cli.main", "subdivide",
                             str(big_input), str(out), "--scheme", "loop", "--levels", "4"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    start = time.monotonic()
    sent = False
    while proc.poll() is None and time.monotonic() < start + 120:
        writing = any(n.endswith(".tmp") for n in os.listdir(out_dir))
        if (phase == "write" and writing) or (phase == "work" and not writing
                                              and time.monotonic() > start + 2):
            # "work": 2 s in, the command has imported meshkit and is reading or subdividing
            proc.send_signal(sig)
            sent = True
            break
        time.sleep(0.001)
    stdout, stderr = proc.communicate(timeout=120)
    return sent, proc.returncode, stderr


@pytest.mark.parametrize("phase", ["work", "write"])
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_leaves_nothing_behind(big_input, tmp_path, sig, code, phase):
    for attempt in range(3):
        out_dir = tmp_path / f"try{attempt}"
        out_dir.mkdir()
        sent, returncode, stderr = _run_and_signal(big_input, out_dir, sig, phase)
        late = returncode == 0 or (out_dir / "out.obj").exists()
        if sent and not late:
            break
        # the temp file was seen in the last instant of the write (the rename had already
        # happened): the output is then complete, which is not what this test is about; retry
        if late:
            mk.read(out_dir / "out.obj").validate()
    assert sent, f"the command ended before the signal could be sent ({stderr})"
    assert returncode == code, stderr
    assert stderr.startswith("error: ") and stderr.count("\n") == 1, stderr
    assert "Traceback" not in stderr
    assert os.listdir(out_dir) == []
