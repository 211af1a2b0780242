"""Coverage-guided fuzzing of the OBJ reader (C, ``obj.c``) with atheris,
libFuzzer's Python driver.

    python tests/fuzz/obj_reader.py [-runs=N] [-max_total_time=S] [corpus/] [libFuzzer flags]

With the extensions built by clang with ``LINEGEO_SANITIZE=fuzzer``
(``make sanitize`` does it in its own copy of the tree), libFuzzer sees
which branches of the C parser each input reaches and breeds the inputs
that reach new ones, starting from the seed files and this module's
structured mutations (``tests/fuzz/mutations.py``), which it mixes with
its own byte-level ones.  Each input must give a reader result whose
arrays agree with each other (faces in range, one label and one polygon
per triangle, the box around the finite vertices) or an error message;
a crash, an out-of-bounds access or undefined behaviour stops the run with
the input saved as ``crash-*``.

A plain build runs too (no C coverage: the mutations are then random).
"""

import os
import sys

# libFuzzer's coverage callbacks live in atheris' core: loaded globally, the
# instrumented extension that follows finds them
sys.setdlopenflags(os.RTLD_NOW | os.RTLD_GLOBAL)
import atheris  # noqa: E402

sys.setdlopenflags(os.RTLD_NOW | os.RTLD_LOCAL)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from linegeo import _kernels  # noqa: E402
from fuzz import mutations  # noqa: E402


def check(data: bytes):
    """Read ``data``; assert the result is one whole, consistent answer."""
    V, F, lab, polygon, names, objects, object_names, error, (lo, hi, bad) = _kernels.read_obj(data)
    if error is not None:
        assert isinstance(error, str) and error, error
        return
    V, F = np.asarray(V), np.asarray(F)
    assert V.ndim == 2 and V.shape[1] == 3 and F.ndim == 2 and F.shape[1] == 3
    if len(F):
        assert 0 <= F.min() and F.max() < len(V), "a face index out of range"
    if isinstance(lab, (int, np.integer)):
        assert -1 <= lab < max(len(names), 1)
    else:
        assert len(lab) == len(F) and (lab >= -1).all() and (lab < len(names)).all()
    if isinstance(objects, (int, np.integer)):
        assert -1 <= objects < max(len(object_names), 1)
    else:
        assert len(objects) == len(F) and (objects >= -1).all() and (objects < len(object_names)).all()
    assert all(isinstance(n, str) for n in names + object_names)
    if polygon is not None:
        assert len(polygon) == len(F) and (np.diff(polygon) >= 0).all()
    finite = np.isfinite(V).all(axis=1)
    assert bad == int((~finite).sum())
    if finite.any():
        assert np.array_equal(lo, V[finite].min(axis=0)) and np.array_equal(hi, V[finite].max(axis=0))


def mutate(data: bytes, max_size: int, seed: int) -> bytes:
    """One of the structured mutations (OBJ-aware) or libFuzzer's own."""
    rng = np.random.default_rng(seed)
    if rng.integers(3) == 0:
        return atheris.Mutate(data, max_size)
    ops = mutations.TEXT_OPS
    out = ops[int(rng.integers(len(ops)))](data, ".obj", rng)
    return out[:max_size]


def seed_corpus(folder: str):
    """The OBJ seeds, written where libFuzzer reads its corpus."""
    os.makedirs(folder, exist_ok=True)
    for name, suffix, data in mutations.seeds():
        if suffix == ".obj":
            with open(os.path.join(folder, f"seed-{name}.obj"), "wb") as f:
                f.write(data)


def main(argv):
    corpus = [a for a in argv[1:] if not a.startswith("-")]
    for folder in corpus[:1]:
        seed_corpus(folder)
    atheris.Setup(argv, check, custom_mutator=mutate)
    atheris.Fuzz()


if __name__ == "__main__":
    main(sys.argv)
