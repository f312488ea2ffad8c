"""One line before a kernel compiles: what, about how long, and that it happens once.

numba compiles a kernel on its first call with a new combination of argument types and keeps
the machine code in its cache (``__pycache__`` beside the sources); later processes load it in
milliseconds. :func:`announce` looks, before such a call, whether the call will compile (no
overload in this process and none in the cache) and, if so, hands one line to :data:`notify`
(stderr by default; ``ancf.kernels.notice.notify = None`` or the environment variable
``ANCF_COMPILE_NOTICE=0`` silence it).
"""
import os
import sys


def _stderr(text):
    print(text, file=sys.stderr, flush=True)


#: receives the one-line notice (None: silent)
notify = None if os.environ.get("ANCF_COMPILE_NOTICE") == "0" else _stderr

_checked = set()  # (dispatcher id, signature) already looked up in this process
_known = set()  # (dispatcher id, _shape_key of the arguments) known not to compile


def _shape_key(a):
    """What numba's type of an argument depends on, without asking numba (its typeof of the 20-40
    arrays of a kernel call took about 1 ms per call, as long as the kernel on a small model)."""
    if hasattr(a, "dtype") and hasattr(a, "flags"):
        f = a.flags
        return (a.dtype.str, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned)
    if isinstance(a, tuple):
        return (type(a),) + tuple(_shape_key(x) for x in a)
    return type(a)


def will_compile(dispatcher, args):
    """True when calling ``dispatcher(*args)`` compiles (not in memory, not in the cache).
    False when it does not, or when numba's dispatcher cannot be asked (then nothing is said)."""
    try:
        fast = (id(dispatcher), tuple(_shape_key(a) for a in args))
        if fast in _known:
            return False
        _known.add(fast)  # from here on this call's types are compiled, or being compiled now
        sig = tuple(dispatcher.typeof_pyval(a) for a in args)
        key = (id(dispatcher), sig)
        if key in _checked or sig in dispatcher.overloads:
            return False
        _checked.add(key)
        cache = getattr(dispatcher, "_cache", None)
        if cache is None:
            return True
        cres = cache.load_overload(sig, dispatcher.targetctx)
        if cres is None:
            return True
        dispatcher.add_overload(cres)  # what the call itself would do on a cache hit
        return False
    except Exception:  # pragma: no cover - a numba without these internals: no notice
        return False


def announce(dispatcher, args, what, seconds):
    """Say in one line that ``what`` compiles now (about ``seconds`` [s] on a 2-core machine),
    once, if calling ``dispatcher(*args)`` will compile; returns whether it will."""
    compiles = will_compile(dispatcher, args)
    if notify is not None and compiles:
        notify(f"ancf: compiling {what} for this machine (about {seconds:.0f} s, once: later runs load it "
               "from the cache)")
    return compiles
