"""One BLAS thread for railstab's own eigen-solves.

railstab's matrices have a few hundred rows at most on the dense path (a
ten-car state matrix is 196×196), and ARPACK's work on the sparse path is
BLAS-2 on tall, thin matrices.  At these sizes BLAS threads only add
synchronisation: on a shared two-core machine a ten-car explorer update took
1.4–6.6 s with the default threading against 0.25–0.36 s with one thread
(``benchmarks/README.md`` has the measurement for the committed code).

:func:`single_blas_thread` limits BLAS to one thread for the duration of a
``with`` block.  The limit is process-wide (BLAS has one thread pool), so the
context is counted: the first block to enter sets the limit and the last to
leave restores the previous setting, which makes it safe to nest and to use
from several threads at once (a sweep on a thread pool).
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["single_blas_thread"]

_lock = threading.Lock()
_depth = 0
_restore: Any = None
_controller: Any = None


def _blas_controller() -> Any:
    """The threadpoolctl controller, created once (it scans the loaded
    libraries, which costs milliseconds), or None without threadpoolctl."""
    global _controller
    if _controller is None:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # a dependency, but only a speed-up
            _controller = False
        else:
            _controller = ThreadpoolController()
    return _controller or None


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """Run the block with BLAS limited to one thread (see the module docs)."""
    global _depth, _restore
    with _lock:
        if _depth == 0:
            controller = _blas_controller()
            if controller is not None:
                _restore = controller.limit(limits=1, user_api="blas")
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0 and _restore is not None:
                _restore.restore_original_limits()
                _restore = None
