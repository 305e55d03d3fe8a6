"""An atomic counter for compiled code: threads take work from a shared ticket.

numba has no atomic operations of its own; this one is LLVM's ``atomicrmw add`` on an
``int64`` array element, so that the threads of a parallel loop can each claim the next
ant as soon as they are free (a thread that starts late, or is descheduled for a while by
another program, simply claims fewer ants) instead of being handed a fixed share up front.
"""

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fetch_add(typingctx, array, index, value):
    """``old = array[index]; array[index] += value; return old``, atomically.

    ``array`` is a 1-D ``int64`` array; the ordering is LLVM's ``monotonic``: the ticket
    itself is all that is shared while threads walk (their results are read after the
    parallel loop has joined them).
    """
    if not (isinstance(array, types.Array) and array.ndim == 1
            and array.dtype == types.int64):
        return None
    sig = types.int64(array, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        array_type = signature.args[0]
        ary = context.make_array(array_type)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, array_type, ary, [args[1]])
        return builder.atomic_rmw("add", ptr, args[2], "monotonic")

    return sig, codegen
