# What the add-on's checks (check_addon*.py) share: one line per check and the mesh's vertices.
import numpy as np

failures = []


def report(ok, text):
    """Prints "ok TEXT" or "FAIL TEXT"; a failure counts toward the exit status."""
    print(("ok " if ok else "FAIL ") + text, flush=True)
    if not ok:
        failures.append(text)


def vertices(obj):
    """The mesh's vertex positions, (N, 3) float32 in its local coordinates (the model's)."""
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def diagonal(V):
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
