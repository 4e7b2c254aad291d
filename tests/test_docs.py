"""Every code block of README.md and docs/*.md runs as written.

The convention (docs are for users, so what they show must work):

- ```python blocks run in order, one namespace per file, with the repository root as the
  working directory;
- in ```bash blocks, every line that starts with ``meshkit `` runs as a command (``&&`` chains
  of meshkit commands too, trailing ``# comments`` are comments) and must exit 0; other lines
  (``pip install ...``) do not run;
- ```text fences, and fences of any other language or none, never run;
- blocks use the bundled meshes (``data/...``) only, never ``../shared``, and write files under
  ``out/`` only (gitignored): a python block creates it (``os.makedirs("out", exist_ok=True)``),
  a bash block says ``mkdir -p out`` for the reader (the test creates it before meshkit lines).

A file whose blocks fail is reported with the block's line number in the Markdown file.
"""

import contextlib
import io
import os
import re
import shlex
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))

_FENCE = re.compile(r"^(?P<indent> {0,3})(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`\s]*)[^`]*$")
_RUN_LANGS = {"python": "python", "py": "python", "bash": "bash", "sh": "bash",
              "shell": "bash"}
# folders a docs block may leave files in (out/) or that tools maintain on their own
_IGNORED_DIRS = {".git", ".venv", "out", "__pycache__", ".pytest_cache", ".hypothesis", "build",
                 "dist"}


def extract_blocks(text):
    """Fenced code blocks of a Markdown text as (language, first line number, code), in order.

    The language is the fence's info string, lower-cased ("" when there is none). A fence
    closes at a line of at least as many of the same fence characters; an unclosed fence runs
    to the end of the text (as CommonMark says).
    """
    blocks, lines = [], text.splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang, start = m.group("fence"), m.group("info").lower(), i + 2
        body = []
        i += 1
        while i < len(lines):
            stripped = lines[i].strip()
            if stripped.startswith(fence[0] * len(fence)) and set(stripped) == {fence[0]}:
                break
            body.append(lines[i][len(m.group("indent")):] if lines[i].startswith(
                m.group("indent")) else lines[i])
            i += 1
        blocks.append((lang, start, "\n".join(body) + "\n"))
        i += 1
    return blocks


def _skippable(part):
    """A setup step of an ``&&`` chain that the test does not run: ``pip install ...`` (the
    package is installed already) and ``mkdir -p ...`` (the test creates out/ itself)."""
    return part[:2] == ["pip", "install"] or part[:2] == ["mkdir", "-p"]


def meshkit_commands(code):
    """The meshkit commands of a bash block: a list of argument lists (without "meshkit").

    A line that starts with ``meshkit `` runs; so do the meshkit parts of an ``&&`` chain whose
    other parts are ``pip install ...`` or ``mkdir -p ...`` (skipped). Other lines (a chain
    without meshkit, ``pip install ...``, ``python -m pytest``) do not run.
    """
    joined = re.sub(r"\\\n", " ", code)
    commands = []
    for line in joined.splitlines():
        if not line.startswith("meshkit ") and "&&" not in line:
            continue
        tokens = shlex.split(line, comments=True)
        parts, part = [], []
        for tok in tokens + ["&&"]:
            if tok != "&&":
                part.append(tok)
            elif part:
                parts.append(part)
                part = []
        if not any(p[0] == "meshkit" for p in parts):
            continue
        for part in parts:
            if _skippable(part):
                continue
            if part[0] != "meshkit" or any(t in ("|", ";", ">", "<", "||") for t in part):
                raise ValueError(f"only plain meshkit commands run in docs: {line!r}")
            commands.append(part[1:])
    return commands


def _run_meshkit(args):
    """Run the meshkit command in this process (saves a Python start per line): (exit code,
    stderr)."""
    from meshkit_cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as exc:       # argparse: --help, usage errors
            code = exc.code if isinstance(exc.code, int) else 1
    return code, err.getvalue()


def _tree():
    out = set()
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = [d for d in dirnames if d not in _IGNORED_DIRS
                       and not d.startswith(".numba_cache") and not d.endswith(".egg-info")]
        out.update(os.path.relpath(os.path.join(dirpath, f), ROOT) for f in filenames)
    return out


def test_extractor_and_command_parser():
    text = ("intro\n```python\nx = 1\n```\n\n```text\nmeshkit nope\n```\n"
            "````bash\npip install .\nmeshkit info data/a.obj  # counts\n"
            "meshkit simplify a.obj b.obj \\\n  --ratio 0.5 && meshkit info b.obj\n````\n"
            "```\nbare\n```\n")
    blocks = extract_blocks(text)
    assert [(lang, line) for lang, line, _ in blocks] == [("python", 3), ("text", 7),
                                                          ("bash", 10), ("", 16)]
    assert blocks[0][2] == "x = 1\n"
    assert meshkit_commands(blocks[2][2]) == [["info", "data/a.obj"],
                                              ["simplify", "a.obj", "b.obj", "--ratio", "0.5"],
                                              ["info", "b.obj"]]
    assert meshkit_commands(blocks[1][2]) == [["nope"]]     # text blocks are never passed in
    with pytest.raises(ValueError):
        meshkit_commands("meshkit info a.obj | head\n")
    # chains: setup parts (pip install, mkdir -p) are skipped, their meshkit parts run
    assert meshkit_commands("pip install . && mkdir -p out && meshkit info a.obj "
                            "&& meshkit info b.obj\npip install \".[test]\" && "
                            "python -m pytest\n") == [["info", "a.obj"], ["info", "b.obj"]]
    with pytest.raises(ValueError):
        meshkit_commands("cd data && meshkit info a.obj\n")


def test_readme_quick_start_chain_runs():
    """README's first command (pip install . && mkdir -p out && meshkit ... && meshkit ...)
    is run for its meshkit parts."""
    readme = (ROOT / "README.md").read_text()
    chain = [code for lang, _, code in extract_blocks(readme) if lang == "bash"][0]
    assert chain.startswith("pip install . && ")
    cmds = meshkit_commands(chain)
    assert [c[0] for c in cmds] == ["simplify", "subdivide"], cmds
    assert cmds[0][:3] == ["simplify", "data/bumpy_torus.obj", "out/torus_low.obj"]


def test_docs_have_blocks_to_run():
    langs = [lang for doc in DOCS for lang, _, _ in extract_blocks(doc.read_text())]
    assert langs.count("python") >= 5 and "bash" in langs


@pytest.mark.parametrize("doc", DOCS, ids=[p.relative_to(ROOT).as_posix() for p in DOCS])
def test_code_blocks_run(doc, monkeypatch):
    rel = doc.relative_to(ROOT).as_posix()
    blocks = [(lang, line, code) for lang, line, code in extract_blocks(doc.read_text())
              if _RUN_LANGS.get(lang)]
    if not blocks:
        pytest.skip(f"{rel} has no python or bash blocks")
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("PYVISTA_OFF_SCREEN", "true")
    if "pyvista" in sys.modules:
        monkeypatch.setattr(sys.modules["pyvista"], "OFF_SCREEN", True)
    before = _tree()
    namespace = {"__name__": f"docs:{rel}"}
    for lang, line, code in blocks:
        where = f"{rel}, block at line {line}"
        assert "../shared" not in code and "shared/data" not in code, (
            f"{where}: docs blocks use the bundled data/ meshes only")
        if _RUN_LANGS[lang] == "python":
            try:
                exec(compile(code, f"<{where}>", "exec"), namespace)
            except Exception as exc:  # noqa: BLE001 - report where in the docs it failed
                pytest.fail(f"{where} raised {type(exc).__name__}: {exc}\n{code}")
        else:
            # a bash block's `mkdir -p out` line does not run (only meshkit lines do)
            (ROOT / "out").mkdir(exist_ok=True)
            for args in meshkit_commands(code):
                code_, err = _run_meshkit(args)
                assert code_ == 0, (f"{where}: meshkit {shlex.join(args)} exited {code_}\n"
                                    f"{err}")
    stray = sorted(_tree() - before)
    assert not stray, f"{rel}: blocks wrote outside out/: {stray}"
