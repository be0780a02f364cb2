"""Files cut short: found before a reader sees them (VTK's PLY reader segfaults on them).

:func:`check_complete` raises a ``ValueError`` naming the file and saying ``file cut
short: N of M bytes`` (or lines, elements) where the file holds less than it promises:

- binary PLY: the bytes the header promises -- fixed-size rows exactly; rows with lists
  from their counts, walked with numpy (one stride check when every list has the same
  length, as triangle meshes have);
- ASCII PLY: one line per element, the last one with all its values;
- ASCII STL: an ``endsolid`` line last (a binary STL's size is checked with its header,
  :func:`shvis.mesh.vtk_readers.check_header`);
- legacy VTK: the numbers (ASCII) or bytes (binary) that ``POINTS``, the cell sections and
  the data arrays declare;
- OBJ: counts declared in comments (``# 1234 vertices``, ``# Faces: 1234``), as many
  exporters write them; face indices past the vertices present;
- VRML: the file must not end inside a node or a list (brackets balance, outside strings
  and comments).

Text formats (PLY, OBJ, VTK) must end their last line: exporters do, and a file cut at a
random byte almost never ends on a line end. A file cut exactly at a line end is found
only where counts are declared (PLY, VTK, OBJ with comment counts) or indices dangle.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
VTK_TYPES = {
    "bit": 1, "unsigned_char": 1, "char": 1, "unsigned_short": 2, "short": 2,
    "unsigned_int": 4, "int": 4, "unsigned_long": 8, "long": 8, "float": 4, "double": 8,
    "vtktypeint64": 8, "vtktypeuint64": 8, "vtkidtype": 8, "vtktypeint32": 4,
}  # fmt: skip
_CELL_SECTIONS = ("VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS", "CELLS")
_OBJ_COUNTS = (
    (re.compile(rb"^#\s*(\d+)\s+vert(?:ex|ices)\b", re.I | re.M), "v", "vertices"),
    (re.compile(rb"^#\s*vert(?:ex|ices)\s*[:=]\s*(\d+)", re.I | re.M), "v", "vertices"),
    (re.compile(rb"^#\s*(\d+)\s+(?:faces|polygons)\b", re.I | re.M), "f", "faces"),
    (re.compile(rb"^#\s*(?:faces|polygons)\s*[:=]\s*(\d+)", re.I | re.M), "f", "faces"),
)


def cut_short(path: Path, have: int, need: int, unit: str) -> ValueError:
    """The error every check raises: ``PATH: file cut short: HAVE of NEED UNIT``."""
    return ValueError(f"{path}: file cut short: {have} of {need} {unit}")


def check_complete(path: Path, data: bytes) -> None:
    """Raise ``ValueError`` if the mesh file ``path`` (its bytes ``data``) is cut short."""
    suffix = path.suffix.lower()
    if suffix == ".ply":
        _check_ply(path, data)
    elif suffix == ".stl":
        _check_stl(path, data)
    elif suffix == ".vtk":
        _check_vtk(path, data)
    elif suffix == ".obj":
        _check_obj(path, data)
    elif suffix in (".wrl", ".vrml"):
        check_vrml_text(path, data.decode("utf-8", errors="replace"))


def _check_line_end(path: Path, data: bytes) -> None:
    """A text file's last line must end: one without its line end was cut there."""
    if data and not data.endswith((b"\n", b"\r")):
        last = data[data.rfind(b"\n") + 1 :][-40:].decode("utf-8", errors="replace")
        raise ValueError(
            f"{path}: file cut short: its last line ({last!r}) has no line end, {len(data)} bytes"
        )


# ---------------------------------------------------------------------- PLY
def _ply_header(path: Path, data: bytes) -> tuple[str, int, list[tuple[str, int, list]]]:
    """Format, header length and elements ``(name, count, [(kind, types...)])``."""
    end = re.search(rb"end_header\r?\n", data)
    if end is None:
        raise ValueError(f"{path}: file cut short: no end_header in its {len(data)} bytes")
    fmt, elements = "", []
    for line in data[: end.start()].decode("ascii", errors="replace").splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "format" and len(words) > 1:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3:
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            props = elements[-1][2]
            if words[1] == "list" and len(words) == 5:
                props.append(("list", PLY_TYPES.get(words[2]), PLY_TYPES.get(words[3])))
            elif len(words) == 3:
                props.append(("scalar", PLY_TYPES.get(words[1])))
    return fmt, end.end(), elements


def _check_ply(path: Path, data: bytes) -> None:
    if not data.startswith(b"ply"):
        return  # the caller says "not a PLY file"
    fmt, start, elements = _ply_header(path, data)
    if fmt == "ascii":
        _check_ply_ascii(path, data, start, elements)
    elif fmt in ("binary_little_endian", "binary_big_endian"):
        order = "<" if fmt == "binary_little_endian" else ">"
        if any(None in prop[1:] for _, _, props in elements for prop in props):
            return  # a type VTK does not know either: its reader says so
        need = start
        for name, count, props in elements:
            need = _ply_element_end(path, data, need, name, count, props, order)
        if len(data) < need:
            raise cut_short(path, len(data), need, "bytes")


def _ply_element_end(path, data, at, name, count, props, order) -> int:
    """Offset past ``count`` rows of element ``name`` starting at ``at`` (binary PLY)."""
    sizes = [np.dtype(p[1]).itemsize for p in props if p[0] == "scalar"]
    lists = [i for i, p in enumerate(props) if p[0] == "list"]
    if not lists:
        return at + count * sum(sizes)
    if len(lists) == 1 and count:
        # the same list length in every row (triangles): one numpy look at every count
        index = lists[0]
        _, count_type, item_type = props[index]
        before = sum(np.dtype(p[1]).itemsize for p in props[:index])
        first, width = at + before, np.dtype(count_type).itemsize
        if first + width > len(data):
            return _walk_rows(path, data, at, name, count, props, order)
        length = int(np.frombuffer(data, order + count_type, 1, first)[0])
        row = sum(sizes) + width + length * np.dtype(item_type).itemsize
        present = min(count, (len(data) - first - width) // row + 1)  # counts in the file
        counts = np.ndarray((present,), order + count_type, data, first, (row,))
        if np.all(counts == length):
            return at + count * row
    return _walk_rows(path, data, at, name, count, props, order)


def _walk_rows(path, data, at, name, count, props, order) -> int:
    """Offset past ``count`` rows with lists of different lengths, row by row."""
    pos = at
    for row in range(count):
        for prop in props:
            if prop[0] == "scalar":
                pos += np.dtype(prop[1]).itemsize
                continue
            width = np.dtype(prop[1]).itemsize
            if pos + width > len(data):
                raise cut_short(path, row, count, f"{name} elements")
            n = int(np.frombuffer(data, order + prop[1], 1, pos)[0])
            pos += width + n * np.dtype(prop[2]).itemsize
        if pos > len(data):
            raise cut_short(path, row, count, f"{name} elements")
    return pos


def _check_ply_ascii(path: Path, data: bytes, start: int, elements) -> None:
    _check_line_end(path, data)
    lines = data[start:].split(b"\n")
    rows = [line for line in lines if line.strip()]
    need = sum(count for _, count, _ in elements)
    if len(rows) < need:
        raise cut_short(path, len(rows), need, "lines")
    for name, count, props in reversed(elements):
        if count == 0:
            continue
        words = rows[need - 1].split()
        fixed = sum(p[0] == "scalar" for p in props)
        lists = [i for i, p in enumerate(props) if p[0] == "list"]
        wanted = fixed
        if len(lists) == 1 and len(words) > lists[0]:
            wanted += 1 + int(float(words[lists[0]]))
        elif lists:
            return  # several lists in a row: the line count is all we check
        if len(words) < wanted:
            raise cut_short(path, len(words), wanted, f"values on the last {name} line")
        return


# ---------------------------------------------------------------------- STL
def _check_stl(path: Path, data: bytes) -> None:
    """An ASCII STL ends with its ``endsolid`` line."""
    if data.lstrip()[:5].lower() == b"solid" and b"facet" in data[:4096].lower():
        last = data.rstrip().rsplit(b"\n", 1)[-1].strip().lower()
        if not last.startswith(b"endsolid"):
            facets = data.lower().count(b"endfacet")
            raise ValueError(
                f"{path}: file cut short: no 'endsolid' line at its end "
                f"({facets} complete facets in {len(data)} bytes)"
            )


# ---------------------------------------------------------------------- VTK
def _check_vtk(path: Path, data: bytes) -> None:
    """The numbers or bytes the legacy file's sections declare (unknown sections: stop)."""
    lines = data.split(b"\n", 4)
    if len(lines) < 5 or not lines[0].startswith(b"# vtk DataFile"):
        return  # the reader says what is wrong
    binary = lines[2].strip().upper() == b"BINARY"
    if not binary:
        _check_line_end(path, data)
    reader = _VtkSections(path, data, len(data) - len(lines[4]), binary)
    reader.walk()


class _VtkSections:
    """Walks a legacy VTK file's sections, counting values (ASCII) or bytes (binary)."""

    def __init__(self, path: Path, data: bytes, pos: int, binary: bool) -> None:
        self.path, self.data, self.pos, self.binary = path, data, pos, binary
        self.points = self.cells = 0

    def line(self) -> list[str] | None:
        """The next non-blank keyword line's words (None at the end)."""
        while self.pos < len(self.data):
            end = self.data.find(b"\n", self.pos)
            end = len(self.data) if end < 0 else end
            words = self.data[self.pos : end].decode("ascii", errors="replace").split()
            self.pos = end + 1
            if words:
                return words
        return None

    def values(self, n: int, kind: str, what: str) -> None:
        """Skip ``n`` values of VTK type ``kind``; raise if the file ends first."""
        if self.binary:
            need = self.pos + n * VTK_TYPES[kind.lower()]
            if need > len(self.data):
                raise cut_short(self.path, len(self.data), need, "bytes")
            self.pos = need
            return
        seen = 0
        while seen < n:
            if self.pos >= len(self.data):
                raise cut_short(self.path, seen, n, f"values of {what}")
            end = self.data.find(b"\n", self.pos)
            end = len(self.data) if end < 0 else end
            seen += len(self.data[self.pos : end].split())
            self.pos = end + 1

    def walk(self) -> None:
        attribute = 0  # points or cells of the POINT_DATA / CELL_DATA section
        while (words := self.line()) is not None:
            key = words[0].upper()
            if key == "DATASET":
                continue
            if key == "POINTS" and len(words) == 3:
                self.points = int(words[1])
                self.values(3 * self.points, words[2], "POINTS")
            elif key in _CELL_SECTIONS and len(words) == 3:
                self.cell_section(key, int(words[1]), int(words[2]))
            elif key in ("POINT_DATA", "CELL_DATA") and len(words) == 2:
                attribute = int(words[1])
            elif key in ("NORMALS", "VECTORS") and len(words) >= 3:
                self.values(3 * attribute, words[2], key)
            elif key == "SCALARS" and len(words) >= 3:
                comps = int(words[3]) if len(words) > 3 else 1
                table = self.line()
                if table is None or table[0].upper() != "LOOKUP_TABLE":
                    raise ValueError(f"{self.path}: file cut short: SCALARS without its table")
                self.values(comps * attribute, words[2], key)
            elif key == "TEXTURE_COORDINATES" and len(words) == 4:
                self.values(int(words[2]) * attribute, words[3], key)
            elif key == "FIELD" and len(words) == 3:
                for _ in range(int(words[2])):
                    array = self.line()
                    if array is None or len(array) != 4:
                        raise ValueError(f"{self.path}: file cut short: FIELD {words[1]}")
                    self.values(int(array[1]) * int(array[2]), array[3], array[0])
            elif key == "METADATA":
                self.skip_metadata()
            else:
                return  # a section this walk does not know: the reader's checks remain

    def cell_section(self, key: str, n: int, size: int) -> None:
        """Old layout (``n size``, ``size`` ints) or 5.x (``OFFSETS`` and ``CONNECTIVITY``)."""
        mark = self.pos
        offsets = self.line()
        if offsets is None or offsets[0].upper() != "OFFSETS":
            self.pos = mark
            self.values(size, "int", key)
            return
        self.values(n, offsets[1], f"{key} OFFSETS")
        connectivity = self.line()
        if connectivity is None:
            raise ValueError(f"{self.path}: file cut short: {key} without CONNECTIVITY")
        self.values(size, connectivity[1], f"{key} CONNECTIVITY")

    def skip_metadata(self) -> None:
        """A METADATA block ends at a blank line."""
        end = self.data.find(b"\n\n", self.pos)
        self.pos = len(self.data) if end < 0 else end + 2


# ---------------------------------------------------------------------- OBJ
def _check_obj(path: Path, data: bytes) -> None:
    _check_line_end(path, data)
    counts = {
        "v": len(re.findall(rb"^v[ \t]", data, re.M)),
        "f": len(re.findall(rb"^f[ \t]", data, re.M)),
    }
    for pattern, key, unit in _OBJ_COUNTS:
        declared = sum(int(n) for n in pattern.findall(data))
        if declared and counts[key] < declared:
            raise cut_short(path, counts[key], declared, unit)
    corners = b" ".join(re.findall(rb"^f[ \t]+(.*)$", data, re.M)).split()
    if corners:
        top = int(np.array([c.split(b"/")[0] for c in corners], dtype=np.int64).max())
        if top > counts["v"]:
            raise ValueError(
                f"{path}: file cut short: a face uses vertex {top} of {counts['v']} vertices"
            )


# ---------------------------------------------------------------------- VRML
_VRML_SKIP = re.compile(r'"(?:\\.|[^"\\])*"|#[^\n]*', re.S)


def check_vrml_text(path: Path, text: str) -> None:
    """The text must not end inside a node (``{``) or a list (``[``): a file cut short."""
    bare = _VRML_SKIP.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), text)  # same lines
    open_at: list[int] = []
    closed = 0
    for match in re.finditer(r"[\[\]{}]", bare):
        if match.group() in "[{":
            open_at.append(match.start())
        elif open_at:
            open_at.pop()
            closed += 1
    if open_at:
        line = bare.count("\n", 0, open_at[0]) + 1
        raise ValueError(
            f"{path}: file cut short: it ends inside {len(open_at)} unclosed node(s) or "
            f"list(s), the first opened on line {line} ({closed} of {closed + len(open_at)} "
            "brackets closed)"
        )
