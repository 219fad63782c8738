"""Atomic file output: write to a temporary file in the target folder, then rename.

A failed run leaves either the previous file or nothing, never a half-written result. An
interrupt (SIGINT) removes the temporary file on the way out; a killed process (SIGKILL)
cannot, so its temporary file, named ``.TARGET.PID.*``, is removed by the next write to the
same target once process PID is gone.
"""

from __future__ import annotations

import contextlib
import glob
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    ``suffix`` (default: that of ``path``) lets writers that append an extension themselves
    (numpy's ``savez``) or that pick a format from it (matplotlib) see the right one.

    The target's folder is created if missing and stale temporaries of dead writers are removed
    first (`remove_stale`). On leaving the block normally the temporary file gets the existing
    file's mode (or 0666 less the umask) and is renamed onto ``path``; on an exception it is
    removed and ``path`` is left untouched.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    suffix : str, optional
        The temporary file's suffix, with its dot (``".npz"``); None for ``path``'s.

    Yields
    ------
    pathlib.Path
        The temporary file ``.NAME.PID.XXXX<suffix>`` in ``path``'s folder (created empty) for
        the caller to write.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(target)
    fd, tmp = tempfile.mkstemp(
        prefix=f".{target.name}.{os.getpid()}.",
        suffix=target.suffix if suffix is None else suffix, dir=target.parent,
    )
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        # (the existing file's mode, or 0666 less the umask).
        if target.exists():
            mode = target.stat().st_mode & 0o7777
        else:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        if tmp_path.exists():
            os.chmod(tmp_path, mode)
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def remove_stale(target: str | os.PathLike) -> list[Path]:
    """Remove the temporary files of writes to ``target`` whose process is gone (killed
    mid-write); returns what was removed.

    Parameters
    ----------
    target : str or os.PathLike
        The target file whose ``.NAME.PID.*`` temporaries are looked for in its folder.

    Returns
    -------
    list of pathlib.Path
        The files removed (those of this process and of live processes are kept).
    """
    target = Path(target)
    removed = []
    for p in target.parent.glob(f".{glob.escape(target.name)}.*"):  # [, *, ? literal
        parts = p.name[len(target.name) + 2:].split(".", 1)
        if not parts[0].isdigit() or int(parts[0]) == os.getpid() or _alive(int(parts[0])):
            continue
        try:
            p.unlink()
            removed.append(p)
        except FileNotFoundError:
            pass
    return removed


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (its folder created if missing).
    text : str
        The whole content.
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


__all__ = ["atomic_path", "remove_stale", "write_text_atomic"]
