"""The kernel layer's structure (docs/conventions.md, "Kernels"): kernel modules use only each
other's public names, and no kernel takes more than 12 parameters (records instead)."""

import ast
from pathlib import Path

import pytest

_KERNELS = Path(__file__).resolve().parents[1] / "meshkit" / "_kernels"
# every kernel module
_ALL = sorted(p.stem for p in _KERNELS.glob("*.py") if p.stem != "__init__")


def _tree(name):
    return ast.parse((_KERNELS / f"{name}.py").read_text())


@pytest.mark.parametrize("name", _ALL)
def test_kernel_modules_import_only_public_names(name):
    for node in ast.walk(_tree(name)):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            private = [a.name for a in node.names if a.name.startswith("_")]
            assert not private, f"{name}.py imports {private} from .{node.module}"


@pytest.mark.parametrize("name", _ALL)
def test_no_kernel_takes_more_than_12_parameters(name):
    for node in ast.walk(_tree(name)):
        if isinstance(node, ast.FunctionDef):
            assert len(node.args.args) <= 12, f"{name}.{node.name}: {len(node.args.args)}"


def test_records_are_module_level_namedtuples():
    # cached kernels find their argument types again only through module-level classes
    from meshkit._kernels import bucketq, flips, layout, qem

    for cls in (layout.Conn, flips.FlipOptions, qem.Surface, qem.Features, bucketq.Queue,
                qem.LoopOptions):
        module = __import__(cls.__module__, fromlist=["x"])
        assert getattr(module, cls.__name__) is cls
    assert layout.Conn._fields == ("he_next", "he_prev", "he_tail", "he_face", "v_he", "f_he",
                                   "v_dead", "e_dead", "f_dead", "counts")


def test_status_is_one_definition():
    from meshkit._kernels import Status, status

    assert {m.name: m.value for m in Status} == status.CODES
    for name, value in status.CODES.items():
        assert Status[name] == value
