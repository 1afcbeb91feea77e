"""Files read and written safely.

* Writes are atomic: a reader sees the old file or the complete new one
  (:func:`write_text_atomic`, :func:`write_json_atomic`).
* Reads of files a user was handed are bounded (:func:`read_bytes`, :func:`read_json`):
  only a regular file is opened (a FIFO would block the reader forever, a device such as
  ``/dev/zero`` never ends), a symbolic link only where it stays inside a given folder, and
  nothing larger than a cap is read or parsed.
* :func:`dumps_strict` is JSON as the standard defines it: a non-finite number is ``null``.
* :class:`FolderLock` keeps a second process out of a folder that one is writing.
"""

from __future__ import annotations

import errno
import json
import math
import os
import stat
import tempfile

#: Default cap of :func:`read_json`: far above any file the project writes (an agent's
#: ``agent.json`` is a few kB, a run's ``report.json`` tens of kB).
JSON_MAX_BYTES = 16 * 2**20


def _umask_mode() -> int:
    """The mode an ordinary ``open(path, "w")`` would give (mkstemp's is 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def publish(tmp: str, path: str) -> None:
    """Give ``tmp`` the usual permissions, then rename it over ``path`` (atomic)."""
    os.chmod(tmp, _umask_mode())
    os.replace(tmp, path)


def write_text_atomic(path, text: str) -> None:
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        publish(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_json_atomic(path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=2, default=_default) + "\n")


def _default(o):
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


# ------------------------------------------------------------------ strict JSON
def finite_or_none(obj):
    """``obj`` with every non-finite float (NaN, inf) replaced by ``None``, recursively
    through dicts, lists and tuples; numpy scalars and arrays become plain Python."""
    import numpy as np

    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return finite_or_none(obj.tolist())
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps_strict(obj, **kw) -> str:
    """``json.dumps`` whose output every JSON parser reads: NaN and infinities as ``null``."""
    return json.dumps(finite_or_none(obj), allow_nan=False, **kw)


# ------------------------------------------------------------------ bounded reads
def _inside(path: str, folder: str) -> bool:
    folder = os.path.realpath(folder)
    return os.path.commonpath([os.path.realpath(path), folder]) == folder


def _open_checked(path, max_bytes: int, within, what: str) -> int:
    """A descriptor of ``path``, opened for reading after the checks of :func:`read_bytes`."""
    path = os.fspath(path)
    st = os.lstat(path)  # FileNotFoundError as usual
    if stat.S_ISLNK(st.st_mode):
        if within is None or not _inside(path, within):
            where = "" if within is None else f" outside {within}"
            raise ValueError(f"{what} {path} is a symbolic link{where} (to {os.path.realpath(path)}): "
                             "refused; put the file itself there.")
    # O_NONBLOCK: a FIFO that slipped in between the check and the open does not block
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        if exc.errno in (errno.ENXIO, errno.EWOULDBLOCK):
            raise ValueError(f"{what} {path} is not a regular file (a FIFO or socket): refused.") from None
        raise
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a device" if stat.S_ISCHR(st.st_mode)
                    or stat.S_ISBLK(st.st_mode) else "a directory" if stat.S_ISDIR(st.st_mode) else "not a file")
            raise ValueError(f"{what} {path} is {kind}, not a regular file: refused.")
        if st.st_size > max_bytes:
            raise ValueError(f"{what} {path} has {st.st_size} bytes, more than the {max_bytes} this reader "
                             "accepts: refused (it is not a file this project wrote).")
    except BaseException:
        os.close(fd)
        raise
    return fd


def check_file(path, max_bytes: int, *, within=None, what: str = "file") -> int:
    """The checks of :func:`read_bytes` without the read (for a file another library opens
    next, such as ``torch.load``'s): the file's size in bytes."""
    fd = _open_checked(path, max_bytes, within, what)
    try:
        return os.fstat(fd).st_size
    finally:
        os.close(fd)


def read_bytes(path, max_bytes: int, *, within=None, what: str = "file") -> bytes:
    """The bytes of ``path``, refused with ``ValueError`` unless it is a regular file of at
    most ``max_bytes`` bytes.  A symbolic link is followed only when ``within`` names a
    folder and the link's target lies inside it (an agent folder's files must stay in the
    folder); otherwise a link is refused.  Never blocks on a FIFO, never reads a device.

    :raises FileNotFoundError: where ``path`` does not exist.
    """
    fd = _open_checked(path, max_bytes, within, what)
    try:
        chunks, left = [], max_bytes + 1
        while left > 0:  # the file may grow after fstat: never read past the cap
            b = os.read(fd, min(left, 1 << 20))
            if not b:
                break
            chunks.append(b)
            left -= len(b)
        data = b"".join(chunks)
        if len(data) > max_bytes:
            raise ValueError(f"{what} {path} grew past {max_bytes} bytes while being read: refused.")
        return data
    finally:
        os.close(fd)


def read_json(path, max_bytes: int = JSON_MAX_BYTES, *, within=None, what: str = "JSON file"):
    """The JSON value in ``path``, read through :func:`read_bytes` (regular file, size cap,
    links only inside ``within``).  Malformed or too deeply nested JSON is a ``ValueError``
    naming the file."""
    data = read_bytes(path, max_bytes, within=within, what=what)
    try:
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(f"{what} {path} is not UTF-8 text ({exc.reason} at byte {exc.start}).") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{what} {path} is not valid JSON: {exc}.") from None
    except RecursionError:
        raise ValueError(f"{what} {path} nests too deeply to be one this project wrote: refused.") from None


# ------------------------------------------------------------------ locks
class FolderLock:
    """An exclusive lock on a folder, held while a process writes into it.

    ``with FolderLock(folder, "a training run"):`` takes ``folder/.lock`` with ``flock``
    without waiting; a second process gets a ``ValueError`` naming the holder's process id.
    The operating system releases the lock when the holder exits, however it ends, so a
    crashed run never leaves the folder locked.  (POSIX only: elsewhere it locks nothing.)
    """

    NAME = ".lock"

    def __init__(self, folder, what: str = "a process"):
        self.folder = os.fspath(folder)
        self.what = what
        self._fd = None

    def acquire(self) -> "FolderLock":
        try:
            import fcntl
        except ImportError:  # not POSIX
            return self
        os.makedirs(self.folder, exist_ok=True)
        path = os.path.join(self.folder, self.NAME)
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            finally:
                os.close(fd)
            raise ValueError(f"{self.folder} is in use by {self.what} (process {holder}): wait for it to end, "
                             "or choose another folder.") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing the descriptor drops the flock
            self._fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False


# ------------------------------------------------------------------ bounded YAML
YAML_MAX_BYTES = 2**20
YAML_MAX_ALIASES = 100
YAML_MAX_NODES = 200_000


def read_yaml(path, max_bytes: int = YAML_MAX_BYTES, *, what: str = "YAML file"):
    """The YAML document in ``path`` by ``yaml.safe_load``'s rules (plain data only), read
    through :func:`read_bytes`, with at most :data:`YAML_MAX_ALIASES` aliases and
    :data:`YAML_MAX_NODES` values once aliases are expanded: an alias bomb (a few lines that
    expand to billions of entries) is refused, not expanded."""
    import yaml

    data = read_bytes(path, max_bytes, what=what)

    class Loader(yaml.SafeLoader):
        aliases = 0

        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                Loader.aliases += 1
                if Loader.aliases > YAML_MAX_ALIASES:
                    raise ValueError(f"{what} {path} has more than {YAML_MAX_ALIASES} aliases (*name): refused.")
            return super().compose_node(parent, index)

    try:
        doc = yaml.load(data.decode("utf-8"), Loader=Loader)  # noqa: S506  (a SafeLoader)
    except UnicodeDecodeError as exc:
        raise ValueError(f"{what} {path} is not UTF-8 text ({exc.reason}).") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{what} {path} is not valid YAML: {exc}") from None
    except RecursionError:
        raise ValueError(f"{what} {path} nests too deeply: refused.") from None
    count = 0
    stack = [doc]
    while stack:  # the size the document has once every alias is expanded
        v = stack.pop()
        count += 1
        if count > YAML_MAX_NODES:
            raise ValueError(f"{what} {path} expands to more than {YAML_MAX_NODES} values: refused.")
        if isinstance(v, dict):
            stack.extend(v.keys())
            stack.extend(v.values())
        elif isinstance(v, (list, tuple, set)):
            stack.extend(v)
    return doc
