"""Files that are either wholly written or not there at all, and result sets with a manifest.

A run killed at any moment (``kill -9``, a full disk, a power cut) must not leave a
file cut in the middle, nor a set of files from two different moments.  Every
result file is therefore written to a temporary name in the same folder, flushed
to disk (``fsync``) and renamed over the old one: the rename is atomic on POSIX,
so a reader sees the old file or the new one.

A set of files is made consistent by :class:`ResultSet`: it deletes the folder's
``manifest.json`` before the first file of a new set is replaced, and writes it
again, listing every file of the set with its size and SHA-256, once they are all
in place.  A folder whose manifest is missing holds an unfinished write; one whose
files do not match their manifest was changed afterwards.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

__all__ = [
    "MANIFEST",
    "ResultSet",
    "atomic_open",
    "atomic_path",
    "atomic_write_text",
    "check_manifest",
    "is_temporary",
    "sha256_file",
    "update_manifest",
]

#: Name of the manifest of a result folder.
MANIFEST = "manifest.json"

_TMP_MARK = ".tmp-"


def _fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (a no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _tmp_name(path: Path) -> Path:
    # hidden, in the same folder (a rename across file systems is not atomic), and
    # keeping the suffix so that writers which infer the format from it still work
    return path.with_name(f".{path.stem}{_TMP_MARK}{os.getpid()}{path.suffix}")


def is_temporary(name: str) -> bool:
    """Whether ``name`` is a temporary file of an unfinished atomic write."""
    return name.startswith(".") and _TMP_MARK in name


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path to write ``path`` through; renamed over ``path`` on success.

    For writers that take a file name (``savefig``, ``to_netcdf``, ``np.savez``).  On
    an exception the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    tmp = _tmp_name(path)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)


@contextlib.contextmanager
def atomic_open(path: Path, mode: str = "w", **kwargs: Any) -> Iterator[IO]:
    """``open(path, mode)`` whose result appears at ``path`` only once it is complete."""
    with atomic_path(Path(path)) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh
        fh.flush()


def atomic_write_text(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns ``path``."""
    with atomic_open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    return Path(path)


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class ResultSet:
    """The files of one result, made consistent by a manifest written last.

    Parameters
    ----------
    folder
        The result folder (created if missing).
    meta
        Extra entries of the manifest (e.g. the version and whether the run is
        complete), JSON-serialisable.

    Use :meth:`write` (or :meth:`path`) for every file of the set, then
    :meth:`commit`.  The first write removes the old manifest, so a reader never
    takes files of a set being replaced for a finished one.
    """

    def __init__(self, folder: Path, meta: dict[str, Any] | None = None) -> None:
        self.folder = Path(folder)
        self.meta = dict(meta or {})
        self.files: list[Path] = []
        self._opened = False

    def _open(self) -> None:
        if self._opened:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        manifest = self.folder / MANIFEST
        if manifest.exists():
            manifest.unlink()
            _fsync_dir(self.folder)
        self._opened = True

    @contextlib.contextmanager
    def path(self, name: str) -> Iterator[Path]:
        """A temporary path for the set's file ``name`` (see :func:`atomic_path`)."""
        self._open()
        target = self.folder / name
        with atomic_path(target) as tmp:
            yield tmp
        self.files.append(target)

    def write(self, name: str, writer: Callable[[IO], None], *, binary: bool = False) -> Path:
        """Write the set's file ``name`` with ``writer(fh)``; returns its path."""
        self._open()
        target = self.folder / name
        mode, kwargs = ("wb", {}) if binary else ("w", {"encoding": "utf-8", "newline": ""})
        with atomic_open(target, mode, **kwargs) as fh:
            writer(fh)
        self.files.append(target)
        return target

    def begin(self) -> None:
        """Mark the folder's set as being replaced (its old manifest goes)."""
        self._open()

    def add(self, path: Path) -> None:
        """Count a file of the folder written (atomically) by other code into the set."""
        self._open()
        self.files.append(Path(path))

    def commit(self) -> Path:
        """Write ``manifest.json`` listing every file written so far; returns its path."""
        self._open()
        entries = {}
        for f in dict.fromkeys(self.files):  # in order, once each
            entries[f.name] = {"bytes": f.stat().st_size, "sha256": sha256_file(f)}
        body = dict(self.meta, files=entries)
        return atomic_write_text(self.folder / MANIFEST, json.dumps(body, indent=1) + "\n")


def update_manifest(folder: Path, paths: list[Path]) -> Path | None:
    """Record rewritten ``paths`` in ``folder``'s manifest, if it has one (else ``None``).

    For commands that replace files of a finished set (``swellgrow plot`` redraws
    the PNGs), so that the manifest keeps telling the truth about them.
    """
    manifest = Path(folder) / MANIFEST
    try:
        body = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(body, dict) or not isinstance(body.get("files"), dict):
        return None
    for f in paths:
        body["files"][Path(f).name] = {"bytes": Path(f).stat().st_size, "sha256": sha256_file(f)}
    return atomic_write_text(manifest, json.dumps(body, indent=1) + "\n")


def check_manifest(folder: Path) -> list[str]:
    """Problems of a result folder's file set: ``[]`` when it is complete and unchanged.

    A missing manifest (an unfinished write), a listed file that is missing or
    whose size or SHA-256 differs from the manifest, each give one line.
    """
    folder = Path(folder)
    manifest = folder / MANIFEST
    try:
        body = json.loads(manifest.read_text(encoding="utf-8"))
        files = body["files"]
        if not isinstance(files, dict):
            raise TypeError("files is not a table")
    except FileNotFoundError:
        return [f"{manifest}: missing (the result files were not completely written)"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return [f"{manifest}: unreadable ({exc})"]
    problems = []
    for name, entry in files.items():
        f = folder / name
        if not f.is_file():
            problems.append(f"{f}: listed in the manifest but missing")
        elif not isinstance(entry, dict) or entry.get("sha256") != sha256_file(f):
            problems.append(f"{f}: differs from the manifest (changed after it was written)")
    return problems
