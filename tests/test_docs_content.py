"""What the user docs must say: the extras as pyproject defines them, one place for the
first-run compile time, guide sections for every feature."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_all_extra_documented_as_pyproject_defines_it():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    (spec,) = extras["all"]
    parts = re.search(r"\[(.*)\]", spec)[1].split(",")
    for doc in ("README.md", "docs/guide.md"):
        text = (ROOT / doc).read_text()
        for extra in parts:
            assert f'".[{extra}]"' in text, (doc, extra)
        line = next(ln for ln in text.splitlines() if '".[all]"' in ln)
        assert "both" not in line, (doc, line)


def test_compile_time_stated_only_in_the_guide():
    for path in ("cli/demo.py", "cli/_common.py"):
        text = (ROOT / path).read_text()
        assert not re.search(r"minute|few minutes|\d+ s\b", text), path
        assert "guide" in text, path


def test_guide_has_batch_tessellate_and_uv_sections():
    guide = (ROOT / "docs/guide.md").read_text()
    sections = re.split(r"^## ", guide, flags=re.M)
    for link, word in (("batch.md", "batch"), ("bezier.md", "tessellate"), ("uv.md", "uv")):
        sec = next((s for s in sections if f"]({link})" in s), None)
        assert sec is not None, link
        assert "```python" in sec and f"meshkit {word}" in sec, link
