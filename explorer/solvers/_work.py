"""Work arrays of the compiled kernel: named tuples of borrowed views.

Numba counts references to every array it passes to a compiled function: two atomic
operations per array argument per call, which measured about 35 % of the kernel's time on the
camera robot (perf: ``NRT_incref`` / ``NRT_decref``). The kernel's arrays all live in one
batch call (:func:`explorer.solvers._kernel.solve_batch_interior` and its siblings allocate
them and hold them until the compiled pose loop returns), so its helpers take *borrowed*
views without a reference count (:func:`borrowed`): the same memory, read and written as
usual.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

__all__ = ["CABLE_ROWS", "Work", "allocate", "borrowed", "borrowed_or_none", "work"]

#: Rows of ``Work.cable`` (12, m): every cable evaluated at the current chord tensions, the
#: fields of :data:`explorer.physics.elastic.ElasticEval` in its order (``V`` is ``V_A``). One
#: 2-D array, not a tuple of 12: a compiled call passes each array as 7 machine words.
CABLE_ROWS = ("H", "V", "T_A", "T_B", "T_LOW", "L0", "Z_LOW", "DV", "D2V", "ALPHA", "L", "DL0")
C_H, C_V, C_T_A, C_T_B, C_T_LOW, C_L0, C_Z_LOW, C_DV, C_D2V, C_ALPHA, C_L, C_DL0 = range(12)

#: The work arrays of one pose solve, reused across the poses of a batch: ``cable`` (12, m),
#: rows :data:`CABLE_ROWS`,
#: the equilibrium residual ``c`` (n,), its Jacobian ``J`` (n, m), the objective's Hessian
#: ``Hm`` (m, m) and gradient ``grad`` (m,), the KKT matrix ``K`` and right-hand side ``r``
#: (m + n + 1), the step ``d`` (m,), the multipliers ``nu`` (n,), the active set ``active``
#: (m,) (0 free, -1 at lo, +1 at hi), the free cables ``free`` (m,), a trial point
#: ``x_trial`` (m,), and ``schur`` (2 n + 4, m + n + 1) for the Schur-complement solve.
Work = namedtuple("Work", "cable c J Hm grad K r d nu active free x_trial schur")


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


def borrowed_or_none(a):
    """:func:`borrowed` for an array, None for None (chosen at compile time by the type).

    In Python ``a`` itself. An overload rather than ``if a is None`` in a jitted function: numba
    prunes that branch only where ``a`` is None-typed, so for an array the result would be
    typed Optional(array), and every callee it reaches compiled once more for the Optional.
    """
    return a


@overload(borrowed_or_none, jit_options={"cache": True})
def _borrowed_or_none(a):
    if isinstance(a, types.NoneType):
        return lambda a: None
    return lambda a: borrowed(a)


def allocate(m, n, schur=True):
    """Storage of the work arrays (owned by the caller, alive for the whole batch).

    Plain numpy, called from Python: the compiled pose loop receives the storage as an
    argument (one compiled level less to link and optimise). Without ``schur`` the
    Schur-complement work space is empty, and every Newton-KKT system is solved in full
    (:func:`explorer.solvers._newton.schur_solve`).
    """
    size = m + n + 1
    return (np.zeros((12, m)), np.zeros(n), np.zeros((n, m)), np.zeros((m, m)), np.zeros(m),
            np.zeros((size, size)), np.zeros(size), np.zeros(m), np.zeros(n),
            np.zeros(m, dtype=np.int64), np.zeros(m, dtype=np.int64), np.zeros(m),
            np.zeros((2 * n + 4 if schur else 0, size)))


@numba.njit(cache=True, inline="always")
def work(store):
    """Borrowed :data:`Work` over the storage of :func:`allocate`."""
    return Work(borrowed(store[0]), borrowed(store[1]), borrowed(store[2]), borrowed(store[3]),
                borrowed(store[4]), borrowed(store[5]), borrowed(store[6]), borrowed(store[7]),
                borrowed(store[8]), borrowed(store[9]), borrowed(store[10]),
                borrowed(store[11]), borrowed(store[12]))
