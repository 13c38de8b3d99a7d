"""Whole-or-nothing file writes: a report file that exists is complete."""

import os
import tempfile


def _atomic(path, write):
    """Call ``write(tmp)`` for a temporary name beside ``path``, then rename it to ``path``."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix="." + os.path.basename(path) + ".", suffix=".partial")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path
