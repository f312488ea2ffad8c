"""A progress bar on standard error (tqdm when installed and the stream is a terminal or CI log)."""
import sys
import time


class Progress:
    """Context manager: ``update(label)`` advances by one item, ``note(text)`` writes a line;
    ``bar=False``: the lines only (for commands whose work is a few long phases)."""

    def __init__(self, total, desc, enabled=True, unit="row", bar=True):
        self.total, self.desc, self.enabled, self.unit, self.bar = total, desc, enabled, unit, bar
        self._bar = None
        self._n = 0
        self._t0 = time.perf_counter()

    def __enter__(self):
        if self.enabled and self.bar:
            try:
                from tqdm import tqdm
                self._bar = tqdm(total=self.total, desc=self.desc, unit=self.unit, file=sys.stderr,
                                 leave=True, dynamic_ncols=True)
            except ImportError:  # pragma: no cover
                self._bar = None
        return self

    def update(self, label=""):
        self._n += 1
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(label, refresh=False)
            self._bar.update(1)
        elif self.bar:  # pragma: no cover
            print(f"{self.desc}: {self._n}/{self.total} {label}", file=sys.stderr)

    def note(self, text):
        """A one-line note on standard error (above the bar), unless disabled (--quiet)."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr, flush=True)

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.close()
        return False
