"""Atomic output: files written to a temporary file beside the target and renamed, and whole
output folders staged beside the target and swapped in by rename.

A reader (or a crash, or an interrupt) therefore sees either the old file / folder or the new
one, never a mixture. An existing folder is replaced only when it is empty or holds exactly what
ancf wrote into it: the manifest :data:`MARKER` (written into the stage just before the swap)
lists every file with its size and sha256 and every subfolder; a folder holding anything else
(or a changed file) is refused, naming the first such entry. Files get the permissions the
umask allows (0644 with the usual 022), not the private 0600 of a bare temporary file.
"""
import contextlib
import ctypes
import hashlib
import json
import os
import shutil
import tempfile

from ..errors import InputError

#: the manifest of an output folder: what ancf wrote into it (JSON: every file with its size and
#: sha256, every subfolder); a folder is replaced as a whole only while it holds exactly that
MARKER = ".ancf-output"


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode():
    """Permissions of a new file under the current umask (0644 for umask 022)."""
    return 0o666 & ~_umask()


def folder_mode():
    """Permissions of a new folder under the current umask (0755 for umask 022)."""
    return 0o777 & ~_umask()


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path in the target's folder; on success it replaces ``path``, on
    failure (or interrupt) it is removed and an existing ``path`` stays untouched."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise InputError(f"{path}: is a folder; give a file name")
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1], dir=folder)
    except OSError as exc:
        raise InputError(f"{path}: cannot write there ({exc.strerror})") from None
    os.close(fd)
    try:
        os.chmod(tmp, file_mode())
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.remove(tmp)
        raise


def write_text(path, text):
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)


def write_json(path, data):
    write_text(path, json.dumps(data, indent=2) + "\n")


# -- checks made before any work starts --------------------------------------------------
def _nearest_existing(path):
    p = os.path.abspath(path)
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            break
        p = parent
    return p


def check_output_file(path, option):
    """Raise InputError (naming ``option``) unless ``path`` can be written as a file."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise InputError(f"{option} {path}: is a folder; give a file name")
    base = _nearest_existing(os.path.dirname(os.path.abspath(path)))
    if not os.path.isdir(base):
        raise InputError(f"{option} {path}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: cannot write into {base} (permission denied)")


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _entries(folder, rel=""):
    """(relative path, DirEntry) of everything below ``folder``, sorted, folders before their
    contents; symbolic links are not followed."""
    with os.scandir(os.path.join(folder, rel) if rel else folder) as it:
        entries = sorted(it, key=lambda d: d.name)
    for d in entries:
        path = f"{rel}/{d.name}" if rel else d.name
        yield path, d
        if d.is_dir(follow_symlinks=False):
            yield from _entries(folder, path)


def write_manifest(folder):
    """Write the manifest of ``folder``: every file (size [bytes], sha256) and subfolder below
    it, so that a later run can tell that the folder holds nothing but what ancf wrote."""
    files, folders = {}, []
    for rel, d in _entries(folder):
        if rel == MARKER or d.is_symlink():
            continue
        if d.is_dir():
            folders.append(rel)
        elif d.is_file():
            files[rel] = {"size": d.stat().st_size, "sha256": _sha256(d.path)}
    path = os.path.join(folder, MARKER)
    with open(path, "w", encoding="utf-8") as fh:
        json.dump({"written_by": "ancf", "note": "the files ancf wrote into this folder; the next run into it "
                   "replaces the folder as a whole only while it holds exactly these", "folders": folders,
                   "files": files}, fh, indent=1)
        fh.write("\n")
    os.chmod(path, file_mode())


def _manifest(folder):
    """The manifest of ``folder`` ({"files": ..., "folders": ...}), or None when it has none."""
    try:
        with open(os.path.join(folder, MARKER), encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, ValueError):
        return None
    if not (isinstance(data, dict) and data.get("written_by") == "ancf" and isinstance(data.get("files"), dict)
            and isinstance(data.get("folders"), list)):
        return None
    return data


def foreign_entry(folder):
    """None when ``folder`` may be replaced as a whole (it is empty, or everything in it is
    listed in its manifest, unchanged); else (relative path, why) of the first entry that is
    not ancf's: "was not written by ancf" or "was changed since ancf wrote it"."""
    manifest = _manifest(folder)
    try:
        if manifest is None:  # nothing in it is known to be ancf's
            names = [rel for rel, _ in _entries(folder)]
            if not names:
                return None  # empty
            return _first_file(folder, "") or names[0], "was not written by ancf"
        folders = set(manifest["folders"])
        for rel, d in _entries(folder):
            if rel == MARKER and d.is_file(follow_symlinks=False):
                continue
            if d.is_symlink():
                return rel, "was not written by ancf"
            if d.is_dir():
                if rel not in folders:
                    return _first_file(folder, rel) or rel, "was not written by ancf"
                continue
            entry = manifest["files"].get(rel)
            if not d.is_file() or not isinstance(entry, dict):
                return rel, "was not written by ancf"
            if d.stat().st_size != entry.get("size") or _sha256(d.path) != entry.get("sha256"):
                return rel, "was changed since ancf wrote it"
    except OSError as exc:
        return os.path.relpath(exc.filename, folder) if exc.filename else ".", "cannot be read"
    return None


def _first_file(folder, rel):
    """The first entry below ``folder/rel`` that is not a folder (None when there is none)."""
    return next((r for r, d in _entries(folder, rel) if r != MARKER and not d.is_dir(follow_symlinks=False)),
                None)


def check_output_folder(path, option):
    """Raise InputError (naming ``option``) unless ``path`` can be created, or replaced as a
    whole because it is empty or holds exactly what ancf wrote into it (its manifest)."""
    path = os.fspath(path)
    full = _target(path, option)
    if os.path.exists(full) and not os.path.isdir(full):
        raise InputError(f"{option} {path}: is an existing file; give a folder")
    for p in {os.path.abspath(path), full}:
        if p == os.path.abspath(os.sep) or p == os.path.expanduser("~"):
            raise InputError(f"{option} {path}: give a folder of its own for the results")
    if os.path.isdir(full):
        foreign = foreign_entry(full)
        if foreign is not None:
            rel, why = foreign
            raise InputError(f"{option} {path}: {os.path.join(path, rel)} {why}; give a new or empty folder")
        if full == os.getcwd():
            raise InputError(f"{option} {path}: is the current folder; give a folder of its own")
    base = _nearest_existing(os.path.dirname(full))
    if not os.path.isdir(base):
        raise InputError(f"{option} {path}: {base} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InputError(f"{option} {path}: cannot write into {base} (permission denied)")


def _target(path, option):
    """The absolute folder that ``path`` names: a symbolic link is followed (its target is
    replaced and the link kept); a link to nothing is refused."""
    full = os.path.abspath(path)
    if os.path.islink(full):
        target = os.path.realpath(full)
        if not os.path.exists(target):
            raise InputError(f"{option} {path}: is a symbolic link to {target}, which does not exist; "
                             "give a folder")
        return target
    return full


def _recheck(path, full, stage, option):
    """Check ``full`` again just before the swap (a file may have been put there during the
    run): when it now holds a foreign file, keep the new results beside it (renamed from the
    stage) and raise InputError naming both."""
    foreign = foreign_entry(full) if os.path.isdir(full) else None
    if foreign is None:
        return
    rel, why = foreign
    for k in range(1, 1000):
        keep = f"{full}.{k}"
        if not os.path.lexists(keep):
            break
    os.rename(stage, keep)
    raise InputError(f"{option} {path}: {os.path.join(path, rel)} {why} (it appeared during the run); "
                     f"the folder is left as it is and the new results are in {keep}")


# -- whole-folder replacement ----------------------------------------------------------
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a, b):
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False when unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    return False


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale(parent, name):
    """Remove staging folders of ``name`` left by processes that no longer run (killed)."""
    prefix = f".{name}.stage-"
    with contextlib.suppress(OSError):
        for entry in os.listdir(parent):
            if not entry.startswith(prefix):
                continue
            pid = entry[len(prefix):].split("-", 1)[0]
            if pid.isdigit() and not _alive(int(pid)):
                _remove(os.path.join(parent, entry))


def _remove(path):
    """Remove a staging folder (or the symbolic link an older version could leave in its place)."""
    if os.path.islink(path) or not os.path.isdir(path):
        with contextlib.suppress(FileNotFoundError):
            os.remove(path)
    else:
        shutil.rmtree(path, ignore_errors=True)


def replace_folder(stage, path):
    """Put the complete folder ``stage`` in the place of ``path`` (whole, by rename) and
    remove the old one. SIGINT and SIGTERM wait until the swap is done."""
    import signal
    blocked = {signal.SIGINT, signal.SIGTERM}
    try:
        old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        old_mask = None
    try:
        _replace(stage, path)
    finally:
        if old_mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def _replace(stage, path):
    if os.path.isdir(path):
        if _exchange(stage, path):
            _remove(stage)  # now the old folder
            return
        old = stage + ".old"
        os.rename(path, old)
        try:
            os.rename(stage, path)
        except BaseException:
            os.rename(old, path)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(stage, path)


@contextlib.contextmanager
def output_folder(path, option="--out"):
    """Yield a fresh staging folder beside ``path``; when the block succeeds its manifest is
    written and the staged folder replaces ``path`` as a whole, and on any failure or interrupt
    it is removed (``path``, if it existed, stays as it was). A ``path`` that is a symbolic
    link keeps pointing to its target, which is the folder replaced."""
    path = os.fspath(path)
    check_output_folder(path, option)
    full = _target(path, option)
    parent, name = os.path.split(full)
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{option} {path}: cannot create {parent} ({exc.strerror})") from None
    _remove_stale(parent, name)
    stage = None
    try:
        stage = tempfile.mkdtemp(prefix=f".{name}.stage-{os.getpid()}-", dir=parent)
        os.chmod(stage, folder_mode())
        yield stage
        write_manifest(stage)
        _recheck(path, full, stage, option)
        replace_folder(stage, full)
    except BaseException:
        if stage is not None:
            _remove(stage)
        raise
