"""Output directories and files, checked before the long work that fills them.

Rules: nothing a user gave is overwritten without ``overwrite`` (``--overwrite`` on the
command line); an output directory is created and shown writable before the first run, so
no result is lost at the end; an output file goes into a directory that exists (a missing
one is more likely a typo than a wish); a bad path is one line naming it and the reason.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path


class OutputError(ValueError):
    """An output path that cannot take the results."""


_REASONS = {
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a part of the path is a file, not a directory",
    errno.EEXIST: "a file of that name exists",
    errno.EROFS: "read-only file system",
    errno.ENOSPC: "no space left on the device",
    errno.ENAMETOOLONG: "the name is too long",
}


def reason(error: OSError) -> str:
    """Why an OS call failed, in words (not errno text)."""
    return _REASONS.get(error.errno, (error.strerror or type(error).__name__).lower())


def output_dir(path: str | Path, files: Sequence[str] = (), overwrite: bool = False) -> Path:
    """``path`` created (with its parents) and checked: a writable directory holding none of ``files``
    (names inside it) unless ``overwrite``. Returns it; OutputError otherwise."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: cannot write results there: it is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as e:
        raise OutputError(f"{out}: cannot write results there: {reason(e)}") from None
    earlier = [name for name in files if (out / name).exists()]
    if earlier and not overwrite:
        raise OutputError(
            f"{out}: holds earlier results ({', '.join(earlier)}); use --overwrite to replace them, "
            "or another directory"
        )
    return out


def output_file(path: str | Path, overwrite: bool = False, inputs: Sequence[str | Path | None] = ()) -> Path:
    """``path``'s directory existing and checked writable, and ``path`` not there unless ``overwrite``, and never
    one of the command's ``inputs``."""
    target = Path(path)
    for source in inputs:
        if source is not None and target.exists() and Path(source).exists() and target.samefile(source):
            raise OutputError(f"{target}: is an input of this command; write the output to another file")
    if target.is_dir():
        raise OutputError(f"{target}: cannot write a file there: it is a directory")
    if target.exists() and not overwrite:
        raise OutputError(f"{target}: exists; use --overwrite to replace it, or another name")
    if not target.parent.exists():
        raise OutputError(
            f"{target}: cannot write it: the directory {target.parent} does not exist; create it "
            "first, or give another path"
        )
    output_dir(target.parent)
    return target


def write_atomically(path: Path, text: str) -> None:
    """``path`` replaced by ``text`` in one step (a reader never sees half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
