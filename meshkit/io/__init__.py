"""Reading and writing meshes: OBJ, OFF, PLY, STL, dispatched by file extension.

``mk.read(path)`` returns a :class:`~meshkit.mesh.Mesh`; ``mk.write(mesh, path)`` writes
atomically (a temporary file in the same directory, renamed into place), so an interrupted or
failed write never leaves a half-written file behind.

What each format carries:

===== ======================================================================================
OBJ   polygons, ``vt`` texture coordinates kept per corner (seams survive), ``vn`` per corner,
      OpenSubdiv tags ``t crease 2/1/0 v0 v1 s`` and ``t corner 1/1/0 v s`` (0-based vertex
      indices) into ``edge_data["crease"]`` / ``vertex_data["corner"]``, written back
OFF   polygons, ASCII (OFF, COFF, NOFF, ...) and binary
PLY   polygons and triangle strips, ASCII and binary (via plyfile); per-vertex or per-face
      texture coordinates become corner UVs
STL   triangles, ASCII and binary; identical positions are welded into shared vertices
===== ======================================================================================
"""

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import InvalidInputError, MeshIOError, NonManifoldError, TopologyError

__all__ = ["read", "write", "check_writable", "atomic_output", "FORMATS"]

FORMATS = ("obj", "off", "ply", "stl")


def _format_of(path, format):
    fmt = (format or Path(path).suffix.lstrip(".")).lower()
    if fmt not in FORMATS:
        raise MeshIOError(f"{path}: unknown mesh format {fmt!r}; meshkit reads and writes "
                          f"{', '.join('.' + f for f in FORMATS)}")
    return fmt


def _module(fmt):
    if fmt == "obj":
        from . import obj as m
    elif fmt == "off":
        from . import off as m
    elif fmt == "ply":
        from . import ply as m
    else:
        from . import stl as m
    return m


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output(path, *, suffix=".tmp", error=MeshIOError):
    """Write a file atomically: yields a temporary path in the folder of ``path`` to write
    to; on a normal exit it is renamed onto ``path`` (``os.replace``).

    Parameters
    ----------
    path : str or Path
        The file to produce.
    suffix : str
        End of the temporary file's name (``.NAME.XXXXXXXX`` + suffix, next to ``path``);
        e.g. ``".tmp.png"`` for a writer that picks the format from the extension.
    error : type
        Exception raised for an OS error (creating, writing or renaming).

    Yields
    ------
    str
        The temporary path (the file exists, empty, with the permissions the umask gives a
        new file).

    Raises
    ------
    error
        ``"{path}: cannot write (reason)"``, naming ``path`` as given, never the temporary
        file.

    Notes
    -----
    The temporary file is removed on any exception, KeyboardInterrupt and SystemExit
    included, so a failure leaves any previous file at ``path`` untouched.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".",
                                   suffix=suffix)
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_umask())
        yield tmp
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        if isinstance(exc, error):
            raise
        raise error(f"{path}: cannot write ({exc.strerror or exc})") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


def write_bytes(data, path, *, error=MeshIOError):
    """Write ``data`` (bytes) to ``path`` atomically and durably (:func:`atomic_output`,
    fsync before the rename)."""
    with atomic_output(path, error=error) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    return os.fspath(path)


def read(path, *, format=None, repair=False):
    """Read a mesh file.

    Parameters
    ----------
    path : str or Path
    format : {"obj", "off", "ply", "stl"}, optional
        Overrides the file extension.
    repair : bool
        Passed to :meth:`Mesh.from_faces`: cut open non-manifold edges and split non-manifold
        vertices instead of raising.

    Returns
    -------
    Mesh

    Raises
    ------
    MeshIOError
        Missing file, unknown format, malformed content (the message names the file and the
        line or element).
    NonManifoldError
        The file's faces do not form an oriented manifold and ``repair`` is False.
    """
    path = os.fspath(path)
    fmt = _format_of(path, format)
    if not os.path.exists(path):
        raise MeshIOError(f"{path}: no such file")
    if os.path.isdir(path):
        raise MeshIOError(f"{path}: is a directory, not a mesh file")
    try:
        return _module(fmt).read(path, repair=repair)
    except NonManifoldError as exc:
        raise NonManifoldError(f"{path}: {exc}", exc.edges, exc.vertices) from None
    except (InvalidInputError, TopologyError) as exc:
        # from_faces on the file's arrays: name the file (the message names the face/vertex)
        raise MeshIOError(f"{path}: {exc}") from None
    except UnicodeDecodeError as exc:
        raise MeshIOError(f"{path}: not a text {fmt.upper()} file ({exc.reason})") from None
    except MemoryError:
        raise MeshIOError(f"{path}: header announces more data than fits in memory") from None


def check_writable(path, *, format=None):
    """Check, before any work, that ``mk.write`` can write ``path``: a known format, an
    existing and writable directory, and not a directory itself. Returns the format.

    Raises
    ------
    MeshIOError
        Naming ``path`` as given.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise MeshIOError(f"{path}: is a directory; give a file name ending in "
                          f"{', '.join('.' + f for f in FORMATS)}")
    fmt = _format_of(path, format)
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        if os.path.exists(directory):
            raise MeshIOError(f"{path}: {os.path.dirname(path) or directory} is not a directory")
        raise MeshIOError(f"{path}: directory {os.path.dirname(path) or directory} does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise MeshIOError(f"{path}: cannot write here (no write permission for the directory "
                          f"{os.path.dirname(path) or '.'})")
    return fmt


def write(mesh, path, *, format=None, **options):
    """Write a mesh file atomically.

    Parameters
    ----------
    mesh : Mesh
    path : str or Path
    format : {"obj", "off", "ply", "stl"}, optional
        Overrides the file extension.
    **options
        Format options: ``binary`` (PLY, STL, OFF; default True for PLY and STL, False for OFF),
        ``precision`` (OBJ/OFF/ASCII STL significant digits; default None: the shortest text
        that reads back as exactly the same float64, Python's ``repr``).

    Returns
    -------
    str
        ``path``.

    Raises
    ------
    MeshIOError
        Unknown format, missing or unwritable directory, a directory as ``path``, a vertex
        with a NaN or infinite position, or any OS error while writing; the message names
        ``path`` as given (never the temporary file).

    Notes
    -----
    The data is written to a temporary file in the target directory and renamed into place
    (``os.replace``), so readers never see a partial file and a failure leaves any previous
    file untouched. The temporary file is removed on any exception, KeyboardInterrupt and
    SystemExit included (the CLI turns SIGTERM into SystemExit). STL stores triangles only;
    polygons are triangulated (ear clipping, as :meth:`Mesh.triangulate`) when written.
    """
    from ..errors import InvalidInputError

    path = os.fspath(path)
    fmt = check_writable(path, format=format)
    try:
        mesh.check_positions()
    except InvalidInputError as exc:
        raise MeshIOError(f"{path}: not written: {exc}") from None
    data = _module(fmt).dumps(mesh, **options)
    write_bytes(data, path)
    return path
