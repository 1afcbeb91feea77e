"""numba's ``njit`` for every compiled kernel of ftsolver (a pass-through where numba is not
installed or ``FTSOLVER_DISABLE_JIT`` is set), and the check that drops stale kernel caches."""

from __future__ import annotations

import os


def drop_stale_kernel_caches(package_dir: str, *source_dirs: str) -> bool:
    """Delete numba's on-disk caches of ``package_dir`` (its ``__pycache__/*.nbi, *.nbc``)
    when any ``.py`` file of ``package_dir`` or ``source_dirs`` changed since they were
    written.  numba keys a function's cache on its own file only: a kernel that calls a kernel
    of another module keeps its stale compiled code after that module changes (an edited
    ``_reach.py`` left ``solver._passes`` running the old elimination).  A digest of the
    sources in ``__pycache__/kernel_sources.sha1`` says what the caches were built from.
    Returns whether caches were dropped; where the folder is not writable, does nothing."""
    import glob
    import hashlib

    h = hashlib.sha1()
    for d in (package_dir, *source_dirs):
        for f in sorted(glob.glob(os.path.join(d, "*.py"))):
            try:
                with open(f, "rb") as fh:
                    h.update(os.path.basename(f).encode() + b"\0" + fh.read())
            except OSError:
                return False
    digest = h.hexdigest()
    cache = os.path.join(package_dir, "__pycache__")
    stamp = os.path.join(cache, "kernel_sources.sha1")
    try:
        with open(stamp) as fh:
            if fh.read().strip() == digest:
                return False
    except OSError:
        pass
    try:
        for f in glob.glob(os.path.join(cache, "*.nbi")) + glob.glob(os.path.join(cache, "*.nbc")):
            try:
                os.remove(f)
            except FileNotFoundError:  # another process dropped it first
                pass
        os.makedirs(cache, exist_ok=True)
        tmp = f"{stamp}.{os.getpid()}.tmp"
        with open(tmp, "w") as fh:
            fh.write(digest + "\n")
        os.replace(tmp, stamp)
    except OSError:
        return False
    return True


try:  # pragma: no cover - exercised in both configurations by the test-suite
    if os.environ.get("FTSOLVER_DISABLE_JIT"):
        raise ImportError
    from numba import njit

    HAVE_NUMBA = True
    drop_stale_kernel_caches(os.path.dirname(os.path.abspath(__file__)))
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f
