"""mk.read / mk.write: format dispatch, atomic writes, errors, every shared mesh."""

import os

import pytest

import meshkit as mk
from meshkit import shapes

from ..conftest import DATA, face_set


def test_unknown_format_and_missing_file(tmp_path):
    with pytest.raises(mk.MeshIOError, match="unknown mesh format"):
        mk.read(tmp_path / "a.xyz")
    with pytest.raises(mk.MeshIOError, match="no such file"):
        mk.read(tmp_path / "a.obj")
    with pytest.raises(mk.MeshIOError, match="directory"):
        mk.write(shapes.cube(), tmp_path / "nope" / "a.obj")
    with pytest.raises(mk.MeshIOError, match="is a directory"):
        (tmp_path / "d.obj").mkdir()
        mk.read(tmp_path / "d.obj")


def test_failed_write_leaves_previous_file_and_no_temp(tmp_path, monkeypatch):
    out = tmp_path / "m.obj"
    mk.write(shapes.cube(), out)
    before = out.read_bytes()
    import meshkit.io as mio

    real_replace = os.replace

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(mio.os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        mk.write(shapes.icosphere(2), out)
    monkeypatch.setattr(mio.os, "replace", real_replace)
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.obj"]


def test_written_file_has_normal_permissions(tmp_path):
    out = tmp_path / "m.off"
    mk.write(shapes.cube(), out)
    assert os.stat(out).st_mode & 0o044  # readable by others, as open() would make it


def test_format_override(tmp_path):
    out = tmp_path / "mesh.txt"
    mk.write(shapes.cube(), out, format="off")
    m = mk.read(out, format="off")
    assert face_set(*m.to_faces()) == face_set(*shapes.cube().to_faces())


def _all_shared_meshes():
    if not DATA.exists():
        return []
    return sorted(str(p.relative_to(DATA)) for p in DATA.rglob("*")
                  if p.suffix.lower() in (".obj", ".off", ".ply", ".stl"))


@pytest.mark.parametrize("rel", _all_shared_meshes())
def test_every_shared_mesh_loads_or_fails_clearly(rel):
    try:
        mk.read(DATA / rel).validate()
    except mk.NonManifoldError as exc:
        assert str(DATA / rel) in str(exc)
        mk.read(DATA / rel, repair=True).validate()
