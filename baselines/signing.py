"""Which folders of pickled state this installation wrote: an HMAC over their files.

Ray Tune keeps an experiment's state in pickles (``tuner.pkl``, and pickled trials inside
its JSON files), and ``Tuner.restore`` unpickles them: restoring a folder someone else made
(a downloaded sweep) runs whatever code they put there.  So a sweep signs its Ray folder
whenever it stops (:func:`sign`) and restores only a folder whose signature checks out
(:func:`verify`):

* the key is 32 random bytes in ``$XDG_CONFIG_HOME/ftgym/sweep.key`` (``~/.config`` by
  default), made on first use, readable by its owner only;
* the signature, ``.ftgym-signature.json`` in the folder, lists the SHA-256 of every file in
  it (relative paths) and an HMAC-SHA256 of that list under the key;
* a folder verifies only when its files are exactly the listed ones with the listed digests
  and the HMAC is the key's: a planted, changed, added or removed file fails, and so does a
  folder signed under another installation's key.

An HMAC rather than a public-key signature: the one who signs and the one who checks are the
same installation, and the key never leaves it.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import secrets

SIGNATURE = ".ftgym-signature.json"
FORMAT = "ftgym-signature/1"
MAX_FILES = 100_000


def key_path() -> str:
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return os.path.join(base, "ftgym", "sweep.key")


def _key(create: bool) -> bytes | None:
    path = key_path()
    try:
        with open(path, "rb") as fh:
            key = fh.read(65)
    except FileNotFoundError:
        if not create:
            return None
        os.makedirs(os.path.dirname(path), mode=0o700, exist_ok=True)
        key = secrets.token_bytes(32)
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:  # made by a concurrent process in between: take that one
            return _key(create=False)
        with os.fdopen(fd, "wb") as fh:
            fh.write(key)
        return key
    if len(key) != 32:
        raise ValueError(f"{path} is not a key of this installation (32 bytes expected): remove it, and sweeps "
                         "signed with it can no longer be restored.")
    return key


def _digests(folder: str) -> dict:
    out = {}
    for root, dirs, files in os.walk(folder, followlinks=False):
        dirs.sort()
        for name in sorted(files):
            path = os.path.join(root, name)
            rel = os.path.relpath(path, folder)
            if rel == SIGNATURE:
                continue
            if os.path.islink(path) or not os.path.isfile(path):
                out[rel] = "not a regular file"
                continue
            h = hashlib.sha256()
            with open(path, "rb") as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    h.update(chunk)
            out[rel] = h.hexdigest()
            if len(out) > MAX_FILES:
                raise ValueError(f"{folder} holds more than {MAX_FILES} files: not a sweep's Ray folder.")
        for d in dirs:  # a link to a folder is listed, never followed
            if os.path.islink(os.path.join(root, d)):
                out[os.path.relpath(os.path.join(root, d), folder)] = "not a regular file"
    return out


def _mac(key: bytes, files: dict) -> str:
    return hmac.new(key, json.dumps(files, sort_keys=True).encode(), hashlib.sha256).hexdigest()


def sign(folder: str) -> None:
    """Sign ``folder`` as this installation's (atomically replaces the signature)."""
    from ftsolver.io import write_json_atomic

    files = _digests(folder)
    write_json_atomic(os.path.join(folder, SIGNATURE), {"format": FORMAT, "files": files,
                                                        "hmac": _mac(_key(create=True), files)})


def verify(folder: str) -> str | None:
    """None where ``folder`` is signed by this installation and unchanged since; otherwise
    the reason it is not to be trusted."""
    from ftsolver.io import read_json

    path = os.path.join(folder, SIGNATURE)
    if not os.path.lexists(path):
        return "it carries no signature of this installation"
    try:
        sig = read_json(path, 64 * 2**20, what="signature")
    except ValueError as exc:
        return str(exc)
    if not isinstance(sig, dict) or sig.get("format") != FORMAT or not isinstance(sig.get("files"), dict):
        return "its signature file is not one this installation writes"
    key = _key(create=False)
    if key is None:
        return f"this installation has no key ({key_path()}): it signed nothing"
    if not hmac.compare_digest(str(sig.get("hmac", "")), _mac(key, sig["files"])):
        return "its signature was not made with this installation's key"
    now = _digests(folder)
    if now != sig["files"]:
        changed = sorted(k for k in set(now) | set(sig["files"]) if now.get(k) != sig["files"].get(k))
        return f"its files changed after it was signed ({', '.join(changed[:5])})"
    return None
