"""The package's one way of compiling a loop: :data:`jit`.

numba's ``njit(cache=True, nogil=True)`` *without* ``fastmath``: no
reassociation and no fused multiply-add, so every floating-point operation is
the one written, in the order written, and a compiled loop gives the bits of
the numpy (or scipy) expression it replaces. Compiled code is cached next to
the module (``__pycache__``), so a process after the first loads it in
milliseconds. numba's cache notices changes to the compiled function's own
file only, so a compiled function calls compiled functions of its own module
only. Used by :mod:`fahp.planners.memory`, :mod:`fahp.planners.dwa`, :mod:`fahp.sim.shapes`,
:mod:`fahp.sim.lrf`, :mod:`fahp.sim.geometry`, :mod:`fahp.sim.clearance`,
:mod:`fahp.planners.route` and :mod:`fahp.planners.shortest`.
"""

from __future__ import annotations

import numba

__all__ = ["jit", "inline"]

#: Decorator of the compiled loops (see the module docstring).
jit = numba.njit(cache=True, nogil=True)
#: The same, for a small function called per element from compiled loops: inlined into
#: them (no call, and no reference counting of the arrays it is handed).
inline = numba.njit(cache=True, nogil=True, inline="always")
