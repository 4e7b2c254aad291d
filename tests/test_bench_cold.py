"""The machinery of ``python -m benchmarks cold`` (benchmarks/bench_cold.py), without running it:
the compile-event recorder, the README Usage block it runs, and one child process. No timings
are asserted (speed targets live in benchmarks/)."""

import json
import os
import textwrap
from pathlib import Path

import pytest

numba = pytest.importorskip("numba")

from benchmarks import bench_cold  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_recorder_names_kernels_and_splits_nested_time():
    from numba import njit

    @njit
    def inner(x):
        return x * 2.0 + 1.0

    @njit
    def outer(x):
        return inner(x) - 3.0

    with bench_cold.CompileRecorder() as rec:
        assert outer(1.5) == 1.0
        outer(2.5)                 # same signature: no second compile
    prefix = f"{__name__}.test_recorder_names_kernels_and_splits_nested_time.<locals>."
    assert set(rec.kernels) == {prefix + "inner", prefix + "outer"}
    o, i = rec.kernels[prefix + "outer"], rec.kernels[prefix + "inner"]
    assert o["count"] == 1 and i["count"] == 1
    # inner compiles while outer is being typed: its time is inside outer's event
    assert o["inclusive"] >= i["inclusive"] > 0
    assert o["self"] == pytest.approx(o["inclusive"] - i["inclusive"])
    assert i["self"] == pytest.approx(i["inclusive"])
    assert rec.total == pytest.approx(o["inclusive"])     # only the outermost event counts
    assert [name for name, _ in rec.top(1, key="inclusive")] == [prefix + "outer"]

    with bench_cold.CompileRecorder() as rec2:            # unregistered on exit, fresh state
        outer(3.5)
    assert rec2.kernels == {} and rec2.total == 0.0
    assert rec.kernels[prefix + "outer"]["count"] == 1


def test_recorder_sees_a_new_signature():
    from numba import njit

    @njit
    def twice(x):
        return x + x

    with bench_cold.CompileRecorder() as rec:
        twice(1)
        twice(1.0)
    (name, stats), = rec.kernels.items()
    assert name.endswith(".twice") and stats["count"] == 2


def test_usage_block_is_the_readme_python_block_under_usage():
    text = (ROOT / "README.md").read_text()
    code = bench_cold.usage_block(text)
    # independent reading: the text between the first ```python fence after the heading and
    # the next closing fence
    after = text[text.index("\n## Usage\n"):]
    start = after.index("```python\n") + len("```python\n")
    assert code == after[start:after.index("\n```", start)] + "\n"
    assert "import meshkit as mk" in code and "mk.simplify(" in code


def test_usage_block_skips_blocks_of_other_sections():
    text = textwrap.dedent("""\
        # t
        ```python
        before = 1
        ```
        ## Usage
        ```bash
        meshkit info a.obj
        ```
        ```python
        usage = 2
        ```
        ## Other
        ```python
        after = 3
        ```
        """)
    assert bench_cold.usage_block(text) == "usage = 2\n"
    with pytest.raises(LookupError):
        bench_cold.usage_block(text.replace("```python\nusage", "```text\nusage"))
    with pytest.raises(LookupError):
        bench_cold.usage_block("no heading\n")


def test_child_process_records_compiles_on_an_empty_cache(tmp_path):
    script = tmp_path / "job.py"
    script.write_text("import numpy as np\n"
                      "from meshkit._kernels.query import bounds\n"
                      "lo, hi = np.empty(3), np.empty(3)\n"
                      "bounds(np.eye(3), np.zeros(3, np.bool_), lo, hi)\n"
                      "assert hi.tolist() == [1.0, 1.0, 1.0]\n")
    cache = tmp_path / "cache"
    cache.mkdir()
    wall, start, data = bench_cold._run_child(["script", str(script)], str(cache),
                                              str(tmp_path))
    assert "error" not in data, data
    assert data["rc"] == 0 and wall > 0 and start > 0
    assert "meshkit._kernels.query.bounds" in data["compile"]["kernels"]
    assert data["code"] == {"meshkit": str(ROOT / "meshkit" / "__init__.py"),
                            "meshkit_cli": str(ROOT / "cli" / "__init__.py")}
    assert data["compile"]["total"] > 0
    assert any(cache.rglob("*.nbi")), "the child did not use NUMBA_CACHE_DIR"
    # second process on the filled cache: loaded, nothing compiled
    _, _, again = bench_cold._run_child(["script", str(script)], str(cache), str(tmp_path))
    assert again["compile"] == {"total": 0.0, "kernels": {}}
    json.dumps(again)


def test_failing_child_reports_the_error(tmp_path):
    script = tmp_path / "bad.py"
    script.write_text("raise RuntimeError('boom')\n")
    os.makedirs(tmp_path / "cache")
    _, _, data = bench_cold._run_child(["script", str(script)], str(tmp_path / "cache"),
                                       str(tmp_path))
    assert "boom" in data["error"]


def test_every_kernel_verb_is_measured_or_named_as_not_run():
    from meshkit_cli.main import COMMANDS

    measured = {name for name, _, _ in bench_cold.VERBS}
    assert measured | set(bench_cold.NOT_RUN) == set(COMMANDS)
    assert not measured & set(bench_cold.NOT_RUN)
    assert set(bench_cold.QUICK_VERBS) <= measured
    for name, args, target in bench_cold.VERBS:
        assert args[0] == name and target == (20 if name == "simplify" else 15)
        for a in args[1:]:
            assert not a.startswith("data/") or (ROOT / a).is_file(), a


def test_child_runs_this_checkouts_cli(tmp_path):
    """meshkit_cli is this checkout's cli/ even where another copy of meshkit is installed on
    sys.path (which an editable install's import hook would not override)."""
    os.makedirs(tmp_path / "cache")
    _, _, data = bench_cold._run_child(["cli", "--version"], str(tmp_path / "cache"),
                                       str(tmp_path))
    assert "error" not in data, data
    assert data["rc"] == 0 and data["compile"] == {"total": 0.0, "kernels": {}}
    assert data["code"] == {"meshkit": str(ROOT / "meshkit" / "__init__.py"),
                            "meshkit_cli": str(ROOT / "cli" / "__init__.py")}
