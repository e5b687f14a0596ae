# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
A timer that ends the process with a given exit code, whatever its threads are doing.

A thread stuck in C or C++ with the GIL held (a middleware call that never returns) stops
every Python thread, and Python's own timers with it: only a native thread can still act. This
is a POSIX timer (``timer_create`` with ``SIGEV_THREAD``) whose expiry starts a thread of the C
library that calls ``_exit(code)``: no Python code and no lock of the interpreter is involved.
Linux (glibc or musl) only; elsewhere :func:`start` returns None and nothing is armed.
"""

import ctypes
import sys
from typing import Callable, Optional

__all__ = ['start']

_CLOCK_MONOTONIC = 1
_SIGEV_THREAD = 2


class _SigEvent(ctypes.Structure):
    """Linux's ``struct sigevent`` (64 bytes) as SIGEV_THREAD uses it."""

    _fields_ = [('value', ctypes.c_void_p), ('signo', ctypes.c_int), ('notify', ctypes.c_int),
                ('function', ctypes.c_void_p), ('attributes', ctypes.c_void_p),
                ('padding', ctypes.c_byte * 32)]


class _TimeSpec(ctypes.Structure):
    _fields_ = [('seconds', ctypes.c_long), ('nanoseconds', ctypes.c_long)]


class _ITimerSpec(ctypes.Structure):
    _fields_ = [('interval', _TimeSpec), ('value', _TimeSpec)]


def start(seconds: float, code: int) -> Optional[Callable[[], None]]:
    """
    End the process with exit code ``code`` in ``seconds`` s unless cancelled.

    Return what cancels the timer, or None where no such timer can be made (then nothing
    happens).
    """
    if not sys.platform.startswith('linux'):
        return None
    libc = ctypes.CDLL(None, use_errno=True)
    try:
        create, settime, delete = libc.timer_create, libc.timer_settime, libc.timer_delete
    except AttributeError:          # a C library without POSIX timers in it (glibc < 2.34)
        return None
    # _exit's one argument is the event's value, passed as an integer: the exit code.
    event = _SigEvent(value=code, notify=_SIGEV_THREAD,
                      function=ctypes.cast(libc._exit, ctypes.c_void_p))
    timer = ctypes.c_void_p()
    if create(_CLOCK_MONOTONIC, ctypes.byref(event), ctypes.byref(timer)) != 0:
        return None
    whole = int(seconds)
    when = _ITimerSpec(value=_TimeSpec(whole, int((seconds - whole) * 1e9)))
    if settime(timer, 0, ctypes.byref(when), None) != 0:
        delete(timer)
        return None

    def cancel() -> None:
        delete(timer)
    return cancel
