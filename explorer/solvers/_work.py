"""Work arrays of the compiled kernel: named tuples of borrowed views.

Numba counts references to every array it passes to a compiled function: two atomic
operations per array argument per call, which measured about 35 % of the kernel's time on the
camera robot (perf: ``NRT_incref`` / ``NRT_decref``). The kernel's arrays all live in one
batch call (:func:`explorer.solvers._kernel.solve_batch`), which owns them until it returns,
so its helpers take *borrowed* views without a reference count (:func:`borrowed`): the same
memory, read and written as usual.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["Cables", "Work", "allocate", "borrowed", "work"]

#: Every cable evaluated at the current chord tensions, each field (m,): see
#: :data:`explorer.physics.elastic.ElasticEval` (``V`` is ``V_A``).
Cables = namedtuple("Cables", "H V T_A T_B T_low L0 z_low dV d2V alpha L dL0")

#: The work arrays of one pose solve, reused across the poses of a batch: ``cable`` (Cables),
#: the equilibrium residual ``c`` (n,), its Jacobian ``J`` (n, m), the objective's Hessian
#: ``Hm`` (m, m) and gradient ``grad`` (m,), the KKT matrix ``K`` and right-hand side ``r``
#: (m + n + 1), the step ``d`` (m,), the multipliers ``nu`` (n,), the active set ``active``
#: (m,) (0 free, -1 at lo, +1 at hi), the free cables ``free`` (m,), a trial point
#: ``x_trial`` (m,).
Work = namedtuple("Work", "cable c J Hm grad K r d nu active free x_trial")


@intrinsic
def _pointer(typingctx, address):
    """Cast an integer address to a void pointer."""
    signature = types.voidptr(address)

    def codegen(context, builder, sig, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return signature, codegen


@numba.njit(cache=True, inline="always")
def borrowed(a):
    """View of ``a`` without a reference count; valid while ``a`` is alive."""
    return numba.carray(_pointer(a.ctypes.data), a.shape, a.dtype)


@numba.njit(cache=True)
def allocate(m, n):
    """Storage of the work arrays (owned by the caller, alive for the whole batch)."""
    size = m + n + 1
    return (np.zeros((12, m)), np.zeros(n), np.zeros((n, m)), np.zeros((m, m)), np.zeros(m),
            np.zeros((size, size)), np.zeros(size), np.zeros(m), np.zeros(n),
            np.zeros(m, dtype=np.int64), np.zeros(m, dtype=np.int64), np.zeros(m))


@numba.njit(cache=True)
def work(store):
    """Borrowed :data:`Work` over the storage of :func:`allocate`."""
    s = borrowed(store[0])
    cable = Cables(s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
    return Work(cable, borrowed(store[1]), borrowed(store[2]), borrowed(store[3]),
                borrowed(store[4]), borrowed(store[5]), borrowed(store[6]), borrowed(store[7]),
                borrowed(store[8]), borrowed(store[9]), borrowed(store[10]),
                borrowed(store[11]))
