"""Cheap, deterministic point functions for the sweep and store fault tests (importable
by worker processes and by a driver run in a subprocess)."""
import math
import os
import time


def wave(a, b, sleep=0.0):
    """A float, an int and the worker's pid (the pid is not part of the answer)."""
    if sleep:
        time.sleep(sleep)
    return {"v": math.sin(a) * math.exp(-b) + a / (b + 1.0), "k": int(a * 10 + b), "pid": os.getpid()}


def wave_sleepy(a, b):
    return wave(a, b, sleep=float(os.environ.get("POINT_SLEEP", "0.05")))


def raises_at(a, b):
    """Raises at a == 2 (a two-line message: only the first is kept)."""
    if a == 2:
        raise ValueError(f"no answer at a={a}\nsecond line")
    return wave(a, b)


def flaky(a, b):
    """Fails while the file named by $FLAKY_FILE exists, at a == 1."""
    if a == 1 and os.path.exists(os.environ.get("FLAKY_FILE", "/nonexistent")):
        raise RuntimeError("transient failure")
    return wave(a, b)


def escapes(a, b):
    return {"v": 0.0, "k": 0, "unbounded": a > 1, "pid": 0}


def dies_at(a, b):
    """The worker process exits (as a crash in compiled code would) at a == 3."""
    if a == 3:
        os._exit(7)
    return wave(a, b)


WARMED = {"by": None}


def warm_here():
    """A sweep warm-up: marks this process (a forked worker inherits the mark)."""
    WARMED["by"] = os.getpid()


def warm_fails():
    raise RuntimeError("warm-up failed")


def warmed_by(a, b):
    """The pid that ran the warm-up in this process's memory, and this process's pid."""
    return {"v": float(a), "k": int(b), "warmed_by": WARMED["by"], "pid": os.getpid()}
