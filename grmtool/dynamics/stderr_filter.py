"""LLVM's notes on loops (``... loop not vectorized ...``) kept off stderr while
grmtool compiles a kernel (:func:`.kernelcache.compiling`): file descriptor 2 becomes a
pipe whose reader passes everything else on to the real stderr."""
from __future__ import annotations

import os
import sys
import threading


class _StderrFilter:
    """While active, file descriptor 2 is a pipe whose reader passes everything on to
    the real stderr except LLVM's notes on loops (``... loop not vectorized ...``)."""

    DROP = (b"loop not vectorized", b"remark: <unknown>:0:0:", b"warning: <unknown>:0:0:")

    def __enter__(self):
        try:
            sys.stderr.flush()
        except Exception:
            pass
        try:
            self.saved = os.dup(2)
        except OSError:                 # no stderr at all: nothing to filter
            self.saved = None
            return self
        r, w = os.pipe()
        os.dup2(w, 2)
        os.close(w)
        self.thread = threading.Thread(target=self._pump, args=(r,), daemon=True)
        self.thread.start()
        return self

    def _pump(self, r: int) -> None:
        buf = b""
        with os.fdopen(r, "rb", buffering=0) as pipe:
            while True:
                chunk = pipe.read(65536)
                if not chunk:
                    break
                buf += chunk
                buf = self._forward(buf, final=False)
        self._forward(buf, final=True)

    def _forward(self, buf: bytes, final: bool) -> bytes:
        *lines, rest = buf.split(b"\n")
        out = [ln + b"\n" for ln in lines if not any(d in ln for d in self.DROP)]
        # a partial line goes on at once (a progress bar), unless it may be LLVM's note
        hold = any(rest.startswith(p) or p.startswith(rest) for p in (b"warning:", b"remark:"))
        if rest and (final or not hold):
            if not any(d in rest for d in self.DROP):
                out.append(rest)
            rest = b""
        if out:
            try:
                os.write(self.saved, b"".join(out))
            except OSError:
                pass
        return rest

    def __exit__(self, *exc):
        try:
            sys.stderr.flush()
        except Exception:
            pass
        if self.saved is None:
            return False
        os.dup2(self.saved, 2)        # the pipe's last writer closes: the reader ends
        self.thread.join(timeout=5)
        os.close(self.saved)
        return False
