"""Per-object roles in a drawing, as Line Art's object "usage".

``lines`` (the default) draws an object's lines and hides what is behind
it; ``occlude`` hides and draws nothing; ``exclude`` neither (it is not in
the ray scene at all); ``intersect`` draws only its intersection lines and
still hides.
"""

from __future__ import annotations

import numpy as np

from .errors import LinegeoError

ROLES = ("lines", "occlude", "exclude", "intersect")


def object_ids(model, names, what="object") -> np.ndarray:
    """The ids of object ``names`` of ``model``; an unknown name is an error
    that lists the model's objects."""
    known = {n: i for i, n in enumerate(model.object_names)}
    out = []
    for n in names:  # one per name asked for
        if n not in known:
            shown = ", ".join(model.object_names[:20]) + (", ..." if len(model.object_names) > 20 else "")
            raise LinegeoError(f"unknown {what} {n!r}; the model's objects are {shown}")
        out.append(known[n])
    return np.asarray(out, np.int64)


def object_roles(model, roles=None, objects=None) -> np.ndarray:
    """The role of every object of ``model``, as indices into ``ROLES``.

    Parameters
    ----------
    roles : dict, optional
        Object name -> role name.
    objects : iterable of str, optional
        Draw only these objects' lines: every other object whose role is
        not given is ``occlude`` (it still hides).

    Raises
    ------
    LinegeoError
        Unknown object names or roles.
    """
    n = len(model.object_names)
    out = np.zeros(n, np.int64)
    if objects is not None:
        names = [objects] if isinstance(objects, str) else list(objects)
        keep = object_ids(model, names)
        out[:] = ROLES.index("occlude")
        out[keep] = ROLES.index("lines")
    if roles:
        if not isinstance(roles, dict):
            raise LinegeoError(f"roles must map object names to roles, got {type(roles).__name__}")
        for name, role in roles.items():  # one per object named
            if role not in ROLES:
                raise LinegeoError(f"unknown role {role!r} for object {name!r}; expected one of {', '.join(ROLES)}")
            out[object_ids(model, [name])[0]] = ROLES.index(role)
    return out


def drawn_objects(roles: np.ndarray, intersection: bool) -> np.ndarray:
    """Boolean per object: its lines of a kind are drawn (intersection
    lines: ``lines`` and ``intersect`` objects; other kinds: ``lines``)."""
    ok = roles == ROLES.index("lines")
    return ok | (roles == ROLES.index("intersect")) if intersection else ok


def excluded_objects(roles: np.ndarray) -> np.ndarray:
    return np.flatnonzero(roles == ROLES.index("exclude"))
