"""Mutations that turn a valid mesh file into the broken ones real inputs
are: bytes flipped, files cut short anywhere, numbers that are not numbers
(``nan``, ``1e999``, ``1e-400``, ``-0``, ``1//``), indices out of range on
either side, line ends of every kind, NUL bytes, megabyte lines, polygons
of 1, 2 and 300 corners, hostile material and object names, broken binary
headers and glTF JSON with lying counts, offsets and URIs.

``case(seed, i)`` is case ``i`` of a run: the same seed file, mutations and
options every time, so a failure found in a long run is replayed from its
number alone.
"""

from __future__ import annotations

import json
import re
import struct
from dataclasses import dataclass

import numpy as np

from .seeds import seeds

#: what a number may be replaced by (text formats)
NUMBERS = ["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e999", "-1e999", "-0", "-0.0", "1e-400", "0", "-1",
           "1//", "2147483648", "-2147483649", "9223372036854775807", "9223372036854775808",
           "-9223372036854775809", "1" + "0" * 40, "1e308", "4.9e-324", "0x1p3", "1.5", "", "+", "-", ".", "e5", "1e",
           "1e+", "--1", "1.2.3", "\u0661", "1_000"]
#: what a face index may be replaced by, beside indices just past either end
INDICES = ["0", "-0", "-1", "2147483647", "2147483648", "-2147483649", "9223372036854775807",
           "9223372036854775808", "-9223372036854775808", "1e3", "1.0", "1/", "1//", "/1", "1/2/3/4", "1//x", "x"]
#: mtllib / usemtl arguments
NAMES = ["", "/dev/zero", "/dev/stdin", "/etc/shadow", "../../../../etc/passwd", "missing.mtl", "a" * 65536,
         "nul\0name", "\u00e9\u4e2d\U0001f600", "  spaced  name  ", ".", "/", "%s%n%x", "con", "*"]
#: hostile values for JSON leaves (glTF)
JSON_VALUES = [-1, 0, 1, 2 ** 31, 2 ** 32 + 1, 2 ** 63, -2 ** 63, 2 ** 64, 1e308, float("nan"), float("inf"), 0.5,
               "x", "", None, [], {}, True, [1e999], "data:application/octet-stream;base64,!!!", "/dev/zero",
               "../../../etc/passwd", "missing.bin", "file:///dev/urandom", "http://127.0.0.1:9/x"]
#: hostile 32-bit words (binary formats)
WORDS = [0, 1, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0xFFFFFFFE, 0x7FC00000, 0x7F800000, 0xFF800000, 0x00000001]

NUMBER_RE = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
TEXT = {".obj", ".off", ".gltf"}  # (PLY and STL are text or binary: see is_text)


def is_text(data: bytes, suffix: str) -> bool:
    if suffix in TEXT:
        return True
    if suffix == ".ply":
        return b"format ascii" in data[:200]
    if suffix == ".stl":
        return data[:5] == b"solid" and b"facet" in data[:400]
    return False


# -- byte-level, every format ------------------------------------------------

def flip_bytes(data, suffix, rng):
    b = bytearray(data)
    for _ in range(int(rng.integers(1, 9))):
        if b:
            b[int(rng.integers(len(b)))] ^= int(rng.integers(1, 256))
    return bytes(b)


def truncate(data, suffix, rng):
    """Cut anywhere: at a random byte, at a line end, inside a number, right
    after a keyword, or within the first bytes (headers)."""
    where = int(rng.integers(5))
    if where == 0 or not data:
        cut = int(rng.integers(len(data) + 1))
    elif where == 1:
        ends = [m.end() for m in re.finditer(rb"\n", data)] or [0]
        cut = int(rng.choice(ends))
    elif where == 2:
        nums = list(NUMBER_RE.finditer(data[:200000]))
        m = nums[int(rng.integers(len(nums)))] if nums else None
        cut = m.start() + int(rng.integers(max(1, m.end() - m.start()))) if m else 0
    elif where == 3:
        keys = [m.end() for m in re.finditer(rb"(?m)^(?:v|vt|vn|f|usemtl|mtllib|o|g|element|facet|vertex) ", data)]
        cut = int(rng.choice(keys)) if keys else len(data) // 2
    else:
        cut = int(rng.integers(min(len(data), 100) + 1))
    return data[:cut]


def insert_bytes(data, suffix, rng):
    """NUL bytes, random bytes or a lone CR inside the file."""
    pos = int(rng.integers(len(data) + 1))
    what = [b"\0", b"\0" * int(rng.integers(2, 64)), bytes(rng.integers(0, 256, int(rng.integers(1, 32)), np.uint8)),
            b"\r", b"\xff\xfe", b"\xef\xbb\xbf"][int(rng.integers(6))]
    return data[:pos] + what + data[pos:]


def splice(data, suffix, rng):
    """The head of this file and the tail of another of the same format."""
    others = [b for _, s, b in seeds() if s == suffix and b != data] or [data]
    other = others[int(rng.integers(len(others)))]
    return data[:int(rng.integers(len(data) + 1))] + other[int(rng.integers(len(other) + 1)):]


# -- text formats ------------------------------------------------------------

def replace_numbers(data, suffix, rng):
    nums = list(NUMBER_RE.finditer(data))
    if not nums:
        return data
    out = bytearray(data)
    for m in sorted((nums[int(i)] for i in rng.integers(len(nums), size=int(rng.integers(1, 4)))),
                    key=lambda m: -m.start()):
        out[m.start():m.end()] = NUMBERS[int(rng.integers(len(NUMBERS)))].encode()
    return bytes(out)


def _lines(data):
    return data.split(b"\n")


def hostile_index(data, suffix, rng):
    """A face index beyond either end, or not an integer (OBJ and OFF)."""
    lines = _lines(data)
    faces = [i for i, l in enumerate(lines) if l.startswith(b"f ")] if suffix == ".obj" else \
        [i for i, l in enumerate(lines) if re.match(rb"^\s*[3-9] ", l)]
    if not faces:
        return replace_numbers(data, suffix, rng)
    n_vertices = sum(l.startswith(b"v ") for l in lines) or 8
    i = faces[int(rng.integers(len(faces)))]
    tokens = lines[i].split()
    k = int(rng.integers(1, len(tokens))) if len(tokens) > 1 else 0
    choices = INDICES + [str(n_vertices + 1), str(-n_vertices - 1), str(-10 ** 12), str(n_vertices)]
    new = choices[int(rng.integers(len(choices)))].encode()
    if b"/" in tokens[k] and rng.integers(2):
        rest = tokens[k].split(b"/")
        rest[int(rng.integers(len(rest)))] = new
        new = b"/".join(rest)
    tokens[k] = new
    lines[i] = b" ".join(tokens)
    return b"\n".join(lines)


def line_ends(data, suffix, rng):
    """CRLF, lone CR, a mix, or no final newline."""
    how = int(rng.integers(4))
    if how == 0:
        return data.replace(b"\r\n", b"\n").replace(b"\n", b"\r\n")
    if how == 1:
        return data.replace(b"\r\n", b"\n").replace(b"\n", b"\r")
    if how == 2:
        lines = data.split(b"\n")
        return b"".join(l + [b"\n", b"\r\n", b"\r"][int(rng.integers(3))] for l in lines)
    return data.rstrip(b"\r\n")


def long_line(data, suffix, rng):
    """A line of about a megabyte: a comment, a vertex with a megabyte
    number, a face of half a million corners, digits without end, or a
    material or object of a megabyte name (or a group of none)."""
    size = 1 << 20
    what = [b"# " + b"x" * size, b"v 1" + b"1" * size + b" 0 0", b"f" + b" 1" * (size // 2),
            b"1" * size, b"v " + b"0 " * (size // 2), b"usemtl " + b"m" * size, b"o " + b"m" * size,
            b"g" + b" " * size][int(rng.integers(8))]
    lines = _lines(data)
    lines.insert(int(rng.integers(len(lines) + 1)), what)
    return b"\n".join(lines)


def polygon_sizes(data, suffix, rng):
    """Faces of 1, 2 and 300 corners (OBJ), or a face count that lies."""
    if suffix != ".obj":
        return replace_numbers(data, suffix, rng)
    n_vertices = max(sum(l.startswith(b"v ") for l in _lines(data)), 1)
    k = [1, 2, 300][int(rng.integers(3))]
    ids = (np.arange(k) % n_vertices) + 1 if rng.integers(2) else rng.integers(1, n_vertices + 1, k)
    face = b"f " + b" ".join(str(int(i)).encode() for i in ids)
    lines = _lines(data)
    lines.insert(int(rng.integers(len(lines) + 1)), face)
    return b"\n".join(lines)


def materials(data, suffix, rng):
    """mtllib and usemtl naming missing or hostile files and names, or a
    material switch before every face."""
    lines = _lines(data)
    if rng.integers(4) == 0:
        out = []
        for j, l in enumerate(lines):
            if l.startswith(b"f "):
                out.append(b"usemtl m%d" % j)
            out.append(l)
        return b"\n".join(out)
    name = NAMES[int(rng.integers(len(NAMES)))].encode("utf-8", "surrogatepass")
    line = (b"mtllib " if rng.integers(2) else b"usemtl ") + name
    lines.insert(int(rng.integers(len(lines) + 1)), line)
    return b"\n".join(lines)


def objects(data, suffix, rng):
    """o and g lines (OBJ) with hostile names, bare, or words that start
    with the letters; or an object or group line before every face."""
    if suffix != ".obj":
        return replace_numbers(data, suffix, rng)
    lines = _lines(data)
    kind = [b"o", b"g"][int(rng.integers(2))]
    if rng.integers(4) == 0:
        out = []
        for j, l in enumerate(lines):
            if l.startswith(b"f "):
                out.append(kind + b" part%d" % (j % 7))
            out.append(l)
        return b"\n".join(out)
    name = NAMES[int(rng.integers(len(NAMES)))].encode("utf-8", "surrogatepass")
    line = [kind + b" " + name, kind, kind + b"\r", kind + b"\t", b"octave " + name, b"group",
            kind + name][int(rng.integers(7))]
    for _ in range(int(rng.integers(1, 4))):
        lines.insert(int(rng.integers(len(lines) + 1)), line)
    return b"\n".join(lines)


def shuffle_lines(data, suffix, rng):
    """Lines deleted, repeated or swapped (faces before their vertices)."""
    lines = _lines(data)
    if len(lines) < 2:
        return data
    i, j = (int(x) for x in rng.integers(len(lines), size=2))
    how = int(rng.integers(3))
    if how == 0:
        del lines[i]
    elif how == 1:
        lines.insert(j, lines[i])
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def geometry(data, suffix, rng):
    """A file that still parses, with geometry real meshes have and
    kernels trip on: collapsed vertices, coincident or flipped faces, a
    flat or a collinear mesh, or a scale near the ends of float64's range."""
    if suffix != ".obj":
        return replace_numbers(data, suffix, rng)
    lines = _lines(data)
    at = [i for i, l in enumerate(lines) if l.startswith(b"v ")]
    faces = [i for i, l in enumerate(lines) if l.startswith(b"f ")]
    if not at:
        return data
    try:
        V = np.array([[float(t) for t in lines[i].split()[1:4]] for i in at])
    except ValueError:
        return data
    if V.ndim != 2 or V.shape[1] != 3:
        return data
    how = int(rng.integers(6))
    if how == 0:  # vertices moved onto others: zero-area faces, repeated corners
        k = rng.integers(len(V), size=max(1, len(V) // 4))
        V[k] = V[rng.integers(len(V), size=len(k))]
    elif how == 1:  # everything in one plane, or on one line
        V[:, 2] = 0.0
        if rng.integers(2):
            V[:, 1] = 0.0
    elif how == 2:  # tiny or huge
        V *= float(rng.choice([1e-300, 1e-160, 1e17, 1e69]))
    elif how == 3 and faces:  # every face twice, some reversed
        extra = [b"f " + b" ".join(lines[i].split()[1:][::-1 if rng.integers(2) else 1]) for i in faces]
        lines += extra
    elif how == 4 and faces:  # faces reversed at random: inconsistent winding
        for i in faces:
            if rng.integers(2):
                lines[i] = b"f " + b" ".join(lines[i].split()[1:][::-1])
    else:  # one point for all
        V[:] = V[0]
    for row, i in zip(V, at):
        lines[i] = b"v %r %r %r" % tuple(float(x) for x in row)
    return b"\n".join(lines)


# -- binary formats ----------------------------------------------------------

def hostile_word(data, suffix, rng):
    """A hostile 32-bit word at an aligned place: STL's triangle count,
    GLB's lengths, a vertex coordinate or an index."""
    if len(data) < 4:
        return data
    places = {".stl": [80], ".glb": [8, 12, 16]}.get(suffix, [])
    b = bytearray(data)
    at = int(rng.choice(places)) if places and rng.integers(2) else int(rng.integers(len(b) // 4)) * 4
    if at + 4 <= len(b):
        struct.pack_into("<I", b, at, WORDS[int(rng.integers(len(WORDS)))])
    return bytes(b)


def _json_leaves(tree, path=()):
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _json_leaves(v, path + (k,))
    elif isinstance(tree, list):
        for k, v in enumerate(tree):
            yield from _json_leaves(v, path + (k,))
    yield path


def _mutate_json(text: bytes, rng) -> bytes:
    try:
        tree = json.loads(text)
    except ValueError:
        return text
    for _ in range(int(rng.integers(1, 4))):
        paths = [p for p in _json_leaves(tree) if p]
        if not paths:
            break
        path = paths[int(rng.integers(len(paths)))]
        node = tree
        for k in path[:-1]:
            node = node[k]
        if rng.integers(8) == 0:
            del node[path[-1]]
        else:
            node[path[-1]] = JSON_VALUES[int(rng.integers(len(JSON_VALUES)))]
    return json.dumps(tree).encode()  # (NaN and Infinity as JavaScript literals, as hostile files write them)


def gltf_json(data, suffix, rng):
    """A glTF's JSON with lying counts, offsets, types, indices or URIs; in
    a GLB the chunk is rewritten with a length that fits or one that lies."""
    if suffix == ".gltf":
        return _mutate_json(data, rng)
    if len(data) < 20:
        return data
    n = struct.unpack_from("<I", data, 12)[0]
    head, rest = data[20:20 + n], data[20 + n:]
    new = _mutate_json(head, rng)
    new += b" " * (-len(new) % 4)
    length = len(new) if rng.integers(4) else int(rng.integers(0, len(new) + 64))
    body = struct.pack("<II", length, 0x4E4F534A) + new + rest
    return data[:8] + struct.pack("<I", 12 + len(body)) + body


TEXT_OPS = [flip_bytes, truncate, insert_bytes, splice, replace_numbers, hostile_index, line_ends, long_line,
            polygon_sizes, materials, objects, shuffle_lines, geometry, geometry]
BINARY_OPS = [flip_bytes, truncate, insert_bytes, splice, hostile_word, replace_numbers]
GLTF_OPS = [gltf_json, gltf_json, gltf_json, flip_bytes, truncate, hostile_word, insert_bytes]


@dataclass(frozen=True)
class Case:
    """One fuzz case: a broken file and the options it is drawn with."""

    number: int
    seed_name: str
    suffix: str
    data: bytes
    mutations: tuple
    weld: bool
    smooth: bool
    crease_angle: float
    hidden: str

    def describe(self) -> str:
        return (f"case {self.number}: {self.seed_name}{self.suffix} <- {'+'.join(self.mutations)} "
                f"(weld={self.weld}, smooth={self.smooth}, crease_angle={self.crease_angle}, hidden={self.hidden})")


def case(seed: int, number: int) -> Case:
    """Case ``number`` of the run with ``seed``: always the same."""
    rng = np.random.default_rng([seed, number])
    pool = seeds()
    name, suffix, data = pool[int(rng.integers(len(pool)))]
    names = []
    for _ in range(int(rng.choice([1, 1, 1, 2, 2, 3]))):
        ops = GLTF_OPS if suffix in (".glb", ".gltf") else TEXT_OPS if is_text(data, suffix) else BINARY_OPS
        op = ops[int(rng.integers(len(ops)))]
        data = op(data, suffix, rng)
        names.append(op.__name__)
    return Case(number, name, suffix, data, tuple(names), weld=bool(rng.integers(4)), smooth=bool(rng.integers(2)),
                crease_angle=float(rng.choice([0.0, 30.0, 89.5, 180.0])),
                hidden=str(rng.choice(["omit", "dashed", "thin"])))
