"""The garbage collector around a real-time Python loop (the closed loop's, or your own).

Left on, a collection lands inside a controller cycle now and then: 0.4-0.8 ms for the
young generations, 34 ms for a full one over numba's 150,000 objects. A loop pauses it
(:func:`pause_collector`), collects the young generations between cycles every
``GC_EVERY_CYCLES`` (:func:`collect_between_cycles`), and resumes it at the end
(:func:`resume_collector`).
"""

from __future__ import annotations

import gc

GC_EVERY_CYCLES = 500  # the loop collects the young generations once per simulated second


def pause_collector() -> tuple[bool, bool]:
    """Collect once, move every object alive now (modules, numba's and MuJoCo's) out of the
    collector's reach (gc.freeze), and turn automatic collection off. Returns (was the
    collector on, had the caller frozen objects), for :func:`resume_collector`."""
    state = (gc.isenabled(), gc.get_freeze_count() > 0)
    gc.collect()
    gc.freeze()
    gc.disable()
    return state


def collect_between_cycles(cycle: int) -> None:
    """Collect the young generations if ``cycle`` (counted from 0) is a multiple of
    ``GC_EVERY_CYCLES``: call it between cycles while the collector is paused."""
    if cycle % GC_EVERY_CYCLES == 0:
        gc.collect(1)


def resume_collector(state: tuple[bool, bool]) -> None:
    """Undo :func:`pause_collector`, given what it returned."""
    was_on, caller_froze = state
    if not caller_froze:  # else the caller's freeze stands (with ours added to it)
        gc.unfreeze()
    if was_on:
        gc.enable()
