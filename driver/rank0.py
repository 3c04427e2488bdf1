"""Work that rank 0 does alone (reading a file, building the initial state), then its result,
or its error, on every rank."""

from __future__ import annotations


def on_rank0(comm, compute):
    """compute() on rank 0; every rank returns its value or raises its exception. An exception
    raised on rank 0 alone would leave the other ranks waiting in the next collective."""
    value, error = None, None
    if comm.Get_rank() == 0:
        try:
            value = compute()
        except Exception as exc:        # re-raised below, on every rank
            error = exc
    value, error = comm.bcast((value, error), root=0)
    if error is not None:
        raise error
    return value
