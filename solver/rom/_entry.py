"""Direct calls of a numba kernel's compiled overload, skipping the dispatcher."""
import numba


def compiled_entry(kernel, args):
    """The entry point of ``kernel``'s overload for exactly the types of ``args`` (after
    a dispatched call with them), or False where there is none (JIT disabled, no such
    overload): the caller then keeps the dispatcher. Calling it with arguments of other
    types is undefined, so it is for callers whose arguments never change type."""
    try:
        cres = kernel.overloads.get(tuple(numba.typeof(x) for x in args))
    except (AttributeError, TypeError, ValueError):
        return False
    ep = getattr(cres, "entry_point", None)
    return ep if callable(ep) else False
