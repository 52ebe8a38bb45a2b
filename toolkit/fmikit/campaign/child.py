"""The pipes between a worker and the process that runs its simulations (its entry point is
:func:`fmikit.campaign.worker.child_main`, arguments IN_FD OUT_FD ROOT).

A C call into an FMU cannot be interrupted, so a worker runs its simulations in this child process and
kills it when a run passes its time limit; a new child takes the next run. The child holds the FMUs'
extractions and loaded binaries for all the runs it does. Messages are pickles with an 8-byte length, on
two pipes (the FMUs may write to stdout). The child exits when its pipe closes, and within a second of
its parent's death (a watchdog thread: it runs even while an FMU's C code loops, since ctypes releases
the GIL), so no simulation outlives its worker.
"""
from __future__ import annotations

import os
import pickle
import select
import struct
import time

_HEADER = struct.Struct("<Q")


class Timeout(Exception):
    pass


class Closed(Exception):
    pass


def send(fd, obj):
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(_HEADER.pack(len(data)) + data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _read(fd, n, deadline):
    chunks, left = [], n
    while left:
        if deadline is not None:
            wait = deadline - time.monotonic()
            if wait <= 0 or not select.select([fd], [], [], wait)[0]:
                raise Timeout
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            raise Closed
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def recv(fd, timeout=None):
    """The next message; Timeout when none starts and ends within ``timeout`` s, Closed at end of file."""
    deadline = None if timeout is None else time.monotonic() + timeout
    (n,) = _HEADER.unpack(_read(fd, _HEADER.size, deadline))
    return pickle.loads(_read(fd, n, deadline))
