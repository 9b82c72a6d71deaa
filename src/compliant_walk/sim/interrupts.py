"""Ctrl-C (SIGINT) as a request instead of an exception, where an exception would do harm.

Python turns SIGINT into a KeyboardInterrupt raised wherever the main thread happens to
be: halfway through writing a file, or inside a callback from C code (which can abort the
interpreter). Inside :func:`deferred_interrupts` a SIGINT only sets a flag, which the code
checks where stopping is safe.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass
class InterruptRequest:
    """``requested``: a Ctrl-C arrived while the request was active."""

    requested: bool = False


_active: list[InterruptRequest] = []  # innermost last; a SIGINT sets every one


def _handler(signum: int, frame: object) -> None:
    for request in _active:
        request.requested = True


@contextmanager
def deferred_interrupts() -> Iterator[InterruptRequest]:
    """While inside, a SIGINT sets the yielded request's ``requested`` instead of raising
    KeyboardInterrupt; on exit the previous handler is back (a request that arrived is not
    raised: the caller decides). Nested uses share one handler. Outside the main thread,
    where Python delivers no signals, and where SIGINT is ignored (a background job, nohup),
    the request is never set and SIGINT's handling stays as it was."""
    request = InterruptRequest()
    if threading.current_thread() is not threading.main_thread() or (
            not _active and signal.getsignal(signal.SIGINT) is signal.SIG_IGN):
        yield request
        return
    outermost = not _active
    previous = signal.signal(signal.SIGINT, _handler) if outermost else None
    _active.append(request)
    try:
        yield request
    finally:
        _active.remove(request)
        if outermost:
            signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)


def caused_by_interrupt(exc: BaseException | None) -> bool:
    """True if ``exc`` is a KeyboardInterrupt or was raised while handling one (its cause
    or context chain holds one): C extensions can turn a Ctrl-C during their import or a
    callback into another error, e.g. ``ImportError: initialization failed``."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False
