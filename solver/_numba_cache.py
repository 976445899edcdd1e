"""Guard against stale numba caches across modules.

numba keys a cached function on its own source file only, yet compiles the njit
functions it calls (from other modules) into it: editing a callee leaves the caller's
cache in place and silently runs old code. We hash every kernel source of the project
(underscore modules of ``solver`` and ``morph_env``, plus the parameter modules the
kernels read constants from) and delete all ``*.nbi``/``*.nbc`` cache files when the
hash changes. Clean clones have no cache, so this only matters on a dev machine.
(With ``NUMBA_CACHE_DIR`` set, clear that directory by hand after editing kernels.)
"""
import hashlib
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ("solver", "morph_env")
EXTRA = ("gel_params.py", "smp_params.py")


def _sources():
    for pkg in PACKAGES:
        for d, _dirs, files in os.walk(os.path.join(ROOT, pkg)):
            if "__pycache__" in d:
                continue
            for f in sorted(files):
                if f.endswith(".py") and (f.startswith("_") and f != "__init__.py" or f in EXTRA):
                    yield os.path.join(d, f)


def guard() -> bool:
    """Clear the project's numba caches if any kernel source changed; True if cleared."""
    h = hashlib.sha1()
    for f in sorted(_sources()):
        try:
            with open(f, "rb") as fh:
                h.update(f.encode() + fh.read())
        except OSError:
            pass
    digest = h.hexdigest()
    stamp_dir = os.path.join(ROOT, "solver", "__pycache__")
    stamp = os.path.join(stamp_dir, "kernel_sources.sha1")
    try:
        with open(stamp) as fh:
            if fh.read().strip() == digest:
                return False
    except OSError:
        pass
    try:
        for pkg in PACKAGES:
            for d, _dirs, files in os.walk(os.path.join(ROOT, pkg)):
                if d.endswith("__pycache__"):
                    for f in files:
                        if f.endswith((".nbi", ".nbc")):
                            os.remove(os.path.join(d, f))
        os.makedirs(stamp_dir, exist_ok=True)
        with open(stamp, "w") as fh:
            fh.write(digest)
    except OSError:
        pass
    return True
