"""shvis' own reader for the geometry subset of VRML 2.0 (VRML97).

It serves the files VTK's importer cannot take (extension fields, PROTOs: it imports
nothing from those).

Why not a library: PyVRML97 2.3.1 (2018, on SimpleParse) parses PROTOs and DEF/USE, but
stops with an internal ``TypeError`` at the first field it does not know -- exactly the
files this reader exists for.

What is read: the scene graph's ``Transform`` hierarchy (translation, rotation, scale,
scaleOrientation, center: ``P' = T C R SR S SR^-1 C^-1 P``), ``Group``, ``Anchor``,
``Billboard``, ``Collision`` (children), ``Switch`` (the chosen child), ``LOD`` (the first,
most detailed level), ``DEF``/``USE``, and each ``Shape``'s ``IndexedFaceSet`` (coord,
coordIndex, ccw -- ``ccw FALSE`` faces are rewound to counter-clockwise --, solid,
convex polygons fanned into triangles, normal + normalIndex, per vertex
or per face, creaseAngle when the file has no normals) or ``IndexedTriangleSet``. Every
Shape instance (a ``USE`` too) becomes one part. PROTO and EXTERNPROTO declarations,
ROUTEs, scripts and interface declarations are parsed over; instances of unknown node
types, unknown fields of the nodes above and unsupported geometry are skipped and named
in the notes the caller turns into one warning.

Units: as in the file. Angles: radians (VRML's own).
"""

from __future__ import annotations

import gzip
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyvista as pv
from scipy.spatial.transform import Rotation

_SPACE = re.compile(r"(?:[\s,]+|#[^\n]*)*")
_NUMBER = re.compile(r"[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_STRING = re.compile(r'"(?:\\.|[^"\\])*"', re.S)
_IDENT = re.compile(r"[^\x00-\x20\"#',.\[\]\\{}\x7f0-9+\-][^\x00-\x20\"#',.\[\]\\{}\x7f]*")
_ROUTE = re.compile(r"ROUTE\s+[^\s.]+\s*\.\s*\S+\s+TO\s+[^\s.]+\s*\.\s*[^\s\]}]+")
_INTERFACE = ("field", "exposedField", "eventIn", "eventOut") + (
    "initializeOnly", "inputOutput", "inputOnly", "outputOnly")  # fmt: skip
_EVENTS = ("eventIn", "eventOut", "inputOnly", "outputOnly")  # declared without a value
_GROUPS = {"Group", "Transform", "Anchor", "Billboard", "Collision", "Switch", "LOD"}
_QUIET = {  # nodes with no geometry of their own: ignored without a word
    "Appearance", "Material", "ImageTexture", "PixelTexture", "MovieTexture",
    "TextureTransform", "Viewpoint", "NavigationInfo", "Background", "Fog", "WorldInfo",
    "DirectionalLight", "PointLight", "SpotLight", "Sound", "AudioClip", "Script",
    "TimeSensor", "TouchSensor", "PlaneSensor", "SphereSensor", "CylinderSensor",
    "ProximitySensor", "VisibilitySensor", "PositionInterpolator",
    "OrientationInterpolator", "ScalarInterpolator", "ColorInterpolator",
    "CoordinateInterpolator", "NormalInterpolator", "Color", "TextureCoordinate",
    "FontStyle",
}  # fmt: skip
_KNOWN_FIELDS = {
    "Transform": {"translation", "rotation", "scale", "scaleOrientation", "center",
                  "children", "bboxCenter", "bboxSize", "addChildren", "removeChildren"},
    "Group": {"children", "bboxCenter", "bboxSize", "addChildren", "removeChildren"},
    "Shape": {"geometry", "appearance"},
    "IndexedFaceSet": {"coord", "coordIndex", "normal", "normalIndex", "normalPerVertex",
                       "ccw", "convex", "solid", "creaseAngle", "color", "colorIndex",
                       "colorPerVertex", "texCoord", "texCoordIndex", "set_coordIndex",
                       "set_normalIndex", "set_colorIndex", "set_texCoordIndex"},
    "IndexedTriangleSet": {"coord", "index", "normal", "normalPerVertex", "ccw", "solid",
                           "color", "colorPerVertex", "texCoord", "set_index"},
    "Coordinate": {"point"},
    "Normal": {"vector"},
}  # fmt: skip
MAX_CREASE_PAIRS = 50_000_000


@dataclass(eq=False)
class Node:
    """One parsed node: its type, its fields (numbers as float arrays) and its line."""

    type: str
    fields: dict = field(default_factory=dict)
    line: int = 0


class VrmlSyntaxError(ValueError):
    """The text is not VRML 2.0 syntax; the message has the line number."""


class _Parser:
    """Recursive descent over the text; numeric arrays are read in one go with numpy."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0
        self.defs: dict[str, Node] = {}
        self.protos: set[str] = set()

    # -- lexing -----------------------------------------------------------------------
    def skip(self) -> None:
        self.pos = _SPACE.match(self.text, self.pos).end()

    def peek(self) -> str:
        self.skip()
        return self.text[self.pos : self.pos + 1]

    def line(self) -> int:
        return self.text.count("\n", 0, self.pos) + 1

    def fail(self, what: str) -> VrmlSyntaxError:
        near = self.text[self.pos : self.pos + 30].split("\n")[0]
        return VrmlSyntaxError(f"line {self.line()}: {what} (at {near!r})")

    def ident(self) -> str:
        self.skip()
        match = _IDENT.match(self.text, self.pos)
        if not match:
            raise self.fail("expected a name")
        self.pos = match.end()
        return match.group()

    def expect(self, char: str) -> None:
        if self.peek() != char:
            raise self.fail(f"expected {char!r}")
        self.pos += 1

    def skip_balanced(self, open_: str, close: str) -> None:
        """Skip from ``open_`` to its matching ``close``, over strings and comments."""
        self.expect(open_)
        depth = 1
        while depth:
            self.skip()
            if self.pos >= len(self.text):
                raise self.fail(f"unclosed {open_!r}")
            char = self.text[self.pos]
            if char == '"':
                self.pos = _STRING.match(self.text, self.pos).end()
                continue
            depth += (char == open_) - (char == close)
            self.pos += 1

    # -- grammar ----------------------------------------------------------------------
    def scene(self) -> list[Node]:
        nodes = []
        while self.peek():
            node = self.statement()
            if node is not None:
                nodes.append(node)
        return nodes

    def statement(self) -> Node | None:
        """A node, DEF/USE, PROTO/EXTERNPROTO declaration or ROUTE (those give None)."""
        if self.text.startswith("ROUTE", self.pos) and _ROUTE.match(self.text, self.pos):
            self.pos = _ROUTE.match(self.text, self.pos).end()
            return None
        word = self.ident()
        if word in ("PROTO", "EXTERNPROTO"):
            self.protos.add(self.ident())
            self.skip_balanced("[", "]")
            if word == "PROTO":
                self.skip_balanced("{", "}")
            else:
                self.value()  # the url
            return None
        if word == "USE":
            name = self.ident()
            if name not in self.defs:
                raise self.fail(f"USE of undefined {name!r}")
            return self.defs[name]
        if word == "DEF":
            name = self.ident()
            node = self.node(self.ident())
            self.defs[name] = node
            return node
        return self.node(word)

    def node(self, type_: str) -> Node:
        node = Node(type_, line=self.line())
        self.expect("{")
        while self.peek() != "}":
            if not self.peek():
                raise self.fail(f"unclosed {type_} node")
            if self.text.startswith(("ROUTE", "PROTO", "EXTERNPROTO"), self.pos):
                self.statement()
                continue
            name = self.ident()
            if name in _INTERFACE:  # Script-style declaration: kind, type, name [value]
                kind = name
                self.ident()
                name = self.ident()
                if kind in _EVENTS:
                    continue
            node.fields[name] = self.value()
        self.pos += 1
        return node

    def value(self):
        char = self.peek()
        if char == "[":
            self.pos += 1
            return self.items()
        if char == '"':
            return self.string()
        if _NUMBER.match(self.text, self.pos):
            return self.numbers(stop=None)
        word = _IDENT.match(self.text, self.pos)
        if word and word.group() in ("TRUE", "FALSE"):
            self.pos = word.end()
            return word.group() == "TRUE"
        if word and word.group() == "NULL":
            self.pos = word.end()
            return None
        if word and word.group() == "IS":
            self.pos = word.end()
            self.ident()
            return None
        return self.statement()

    def string(self) -> str:
        match = _STRING.match(self.text, self.pos)
        if not match:
            raise self.fail("unterminated string")
        self.pos = match.end()
        return match.group()[1:-1]

    def numbers(self, stop: str | None) -> np.ndarray:
        """A run of numbers: to ``stop`` (``"]"``) in one numpy call, or while they last."""
        if stop is not None:
            end = self.text.find(stop, self.pos)
            chunk = self.text[self.pos : end if end >= 0 else len(self.text)]
            if "#" in chunk:
                chunk = re.sub(r"#[^\n]*", " ", chunk)
            try:
                values = np.array(chunk.replace(",", " ").split(), dtype=np.float64)
            except ValueError:
                values = None  # mixed content (hex, or nodes after numbers): the slow way
            if values is not None and end >= 0:
                self.pos = end
                return values
        out = []
        while True:
            self.skip()
            match = _NUMBER.match(self.text, self.pos)
            if not match:
                return np.array(out, dtype=np.float64)
            token = match.group()
            out.append(float(int(token, 16)) if "x" in token.lower() else float(token))
            self.pos = match.end()

    def items(self) -> list | np.ndarray:
        """The inside of ``[ ... ]``: a number array, or a list of strings / nodes."""
        if _NUMBER.match(self.text, _SPACE.match(self.text, self.pos).end()):
            self.skip()
            values = self.numbers(stop="]")
            self.expect("]")
            return values
        out = []
        while self.peek() != "]":
            if not self.peek():
                raise self.fail("unclosed '['")
            if self.peek() == '"':
                out.append(self.string())
                continue
            node = self.statement()
            if node is not None:
                out.append(node)
        self.pos += 1
        return out


def read_text(path: Path) -> str:
    """The file's text (gzip-compressed files, ``.wrz``, are opened too), header checked."""
    raw = path.read_bytes()
    if raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    text = raw.decode("utf-8", errors="replace")
    if not text.strip():
        raise ValueError(f"{path}: empty file")
    head = text.lstrip()[:16]
    if head.startswith("#VRML V1.0"):
        raise ValueError(f"{path}: VRML 1.0 is not supported (VRML 2.0 / VRML97 is)")
    if not head.startswith(("#VRML V2.0", "#X3D")):
        raise ValueError(f"{path}: not a VRML 2.0 file (no '#VRML V2.0' header)")
    return text


def read_vrml(path: Path | str) -> tuple[pv.PolyData, list[str]]:
    """Triangles of every Shape in the file, world coordinates, with notes on what was skipped.

    The PolyData has point ``Normals`` (unit), cell ``part_id`` (one per Shape
    instance) and cell ``two_sided`` (1 where the geometry says ``solid FALSE``: its
    winding does not tell the outside). Raises ``ValueError`` naming the file for syntax
    errors (with the line) and for files without any supported geometry.
    """
    path = Path(path)
    parser = _Parser(read_text(path))
    try:
        roots = parser.scene()
    except VrmlSyntaxError as exc:
        raise ValueError(f"{path}: VRML syntax error, {exc}") from exc
    walker = _Walker(parser.protos)
    for root in roots:
        walker.visit(root, np.eye(4))
    if not walker.parts:
        said = f" ({'; '.join(walker.notes())})" if walker.notes() else ""
        raise ValueError(f"{path}: no IndexedFaceSet or IndexedTriangleSet geometry{said}")
    return _merge(walker.parts), walker.notes()


class _Walker:
    """Walks the scene graph with the current 4x4 transform and collects triangle parts."""

    def __init__(self, protos: set[str]) -> None:
        self.protos = protos
        self.parts: list[tuple[np.ndarray, np.ndarray, np.ndarray, bool]] = []
        self.skipped: dict[str, set[str]] = {
            "PROTO instances": set(), "unknown nodes": set(), "unsupported geometry": set(),
            "unknown fields": set(), "not followed": set(),
        }  # fmt: skip

    def notes(self) -> list[str]:
        return [f"{k}: {', '.join(sorted(v))}" for k, v in self.skipped.items() if v]

    def check_fields(self, node: Node) -> None:
        known = _KNOWN_FIELDS.get(node.type)
        if known is not None:
            for name in sorted(set(node.fields) - known):
                self.skipped["unknown fields"].add(f"{node.type}.{name}")

    def visit(self, node, matrix: np.ndarray) -> None:
        if not isinstance(node, Node):
            return
        self.check_fields(node)
        if node.type in _GROUPS:
            if node.type == "Transform":
                matrix = matrix @ transform_matrix(node.fields)
            for child in _children(node):
                self.visit(child, matrix)
        elif node.type == "Shape":
            geometry = node.fields.get("geometry")
            if isinstance(geometry, Node):
                self.check_fields(geometry)
                self.shape(geometry, matrix)
        elif node.type == "Inline":
            self.skipped["not followed"].add("Inline")
        elif node.type in self.protos:
            self.skipped["PROTO instances"].add(node.type)
        elif node.type not in _QUIET:
            self.skipped["unknown nodes"].add(node.type)

    def shape(self, geometry: Node, matrix: np.ndarray) -> None:
        if geometry.type == "IndexedFaceSet":
            triangles = face_set(geometry)
        elif geometry.type == "IndexedTriangleSet":
            triangles = triangle_set(geometry)
        else:
            self.skipped["unsupported geometry"].add(geometry.type)
            return
        if triangles is None:
            return
        points, faces, normals = triangles
        linear = matrix[:3, :3]
        points = points @ linear.T + matrix[:3, 3]
        normals = normals @ np.linalg.inv(linear)  # inverse transpose, row vectors
        if np.linalg.det(linear) < 0:
            faces = faces[:, [0, 2, 1]]
        normals /= np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
        self.parts.append((points, faces, normals, geometry.fields.get("solid", True) is False))


def _children(node: Node) -> list:
    fields = node.fields
    if node.type == "Switch":
        choice = _as_list(fields.get("choice", fields.get("children", [])))
        which = int(np.asarray(fields.get("whichChoice", -1)).ravel()[0])
        return [choice[which]] if 0 <= which < len(choice) else []
    if node.type == "LOD":
        levels = _as_list(fields.get("level", fields.get("children", [])))
        return levels[:1]
    return _as_list(fields.get("children", []))


def _as_list(value) -> list:
    if value is None:
        return []
    return value if isinstance(value, list) else [value]


def _vector(fields: dict, name: str, default) -> np.ndarray:
    value = fields.get(name)
    if isinstance(value, np.ndarray) and value.size == len(default):
        return value
    return np.asarray(default, dtype=np.float64)


def _axis_angle(value: np.ndarray) -> np.ndarray:
    axis, angle = value[:3], value[3]
    norm = np.linalg.norm(axis)
    if norm == 0 or angle == 0:
        return np.eye(3)
    return Rotation.from_rotvec(axis / norm * angle).as_matrix()


def transform_matrix(fields: dict) -> np.ndarray:
    """4x4 of a Transform node: ``T C R SR S SR^-1 C^-1`` (VRML97 6.52)."""

    def affine(linear=None, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
        out = np.eye(4)
        out[:3, :3] = np.eye(3) if linear is None else linear
        out[:3, 3] = offset
        return out

    t = _vector(fields, "translation", [0, 0, 0])
    c = _vector(fields, "center", [0, 0, 0])
    r = _axis_angle(_vector(fields, "rotation", [0, 0, 1, 0]))
    sr = _axis_angle(_vector(fields, "scaleOrientation", [0, 0, 1, 0]))
    s = np.diag(_vector(fields, "scale", [1, 1, 1]))
    return (
        affine(offset=t) @ affine(offset=c) @ affine(r) @ affine(sr) @ affine(s)
        @ affine(sr.T) @ affine(offset=-c)
    )  # fmt: skip


def _points(node, name: str) -> np.ndarray | None:
    if not isinstance(node, Node):
        return None
    values = node.fields.get(name)
    if not isinstance(values, np.ndarray) or values.size < 3:
        return None
    return values[: values.size // 3 * 3].reshape(-1, 3)


def face_set(node: Node):
    """(points, faces, normals) per corner-unique vertex of an IndexedFaceSet, or None."""
    fields = node.fields
    points = _points(fields.get("coord"), "point")
    index = np.asarray(fields.get("coordIndex", np.zeros(0)), dtype=np.int64).ravel()
    if points is None or index.size == 0:
        return None
    if index[-1] != -1:
        index = np.append(index, -1)
    ends = np.flatnonzero(index == -1)
    starts = np.concatenate([[0], ends[:-1] + 1])
    sizes = ends - starts
    keep = sizes >= 3
    starts, sizes = starts[keep], sizes[keep]
    n_tri = sizes - 2
    face_of_tri = np.repeat(np.arange(len(sizes)), n_tri)
    k = np.arange(n_tri.sum()) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri) + 1
    first = starts[face_of_tri]
    corners = np.stack([first, first + k, first + k + 1], axis=1)  # positions in coordIndex
    if not fields.get("ccw", True):
        corners = corners[:, [0, 2, 1]]
    vertex = index[corners]
    if vertex.min() < 0 or vertex.max() >= len(points):
        raise ValueError(f"coordIndex out of range at the IndexedFaceSet on line {node.line}")
    # polygon face number of each triangle, counting the dropped short polygons too
    face_number = np.flatnonzero(keep)[face_of_tri]
    normals = _file_normals(fields, index, corners, vertex, face_number)
    if normals is None:
        normals = crease_normals(points, vertex, float(np.ravel(fields.get("creaseAngle", 0))[0]))
    return _unique_corners(points, vertex, normals)


def _file_normals(fields, index, corners, vertex, face_number):
    """(T, 3, 3) corner normals from the file's Normal node, or None."""
    vectors = _points(fields.get("normal"), "vector")
    if vectors is None:
        return None
    normal_index = fields.get("normalIndex")
    normal_index = None if normal_index is None else np.asarray(normal_index, np.int64).ravel()
    if fields.get("normalPerVertex", True):
        if normal_index is not None and normal_index.size:
            if normal_index.size < index.size - 1:
                return None
            which = np.append(normal_index, -1)[corners]
        else:
            which = vertex
    else:
        per_face = normal_index if normal_index is not None and normal_index.size else None
        face = per_face[face_number] if per_face is not None else face_number
        which = np.repeat(face[:, None], 3, axis=1)
    if which.min() < 0 or which.max() >= len(vectors):
        return None
    return vectors[which]


def crease_normals(points: np.ndarray, vertex: np.ndarray, crease: float) -> np.ndarray:
    """(T, 3, 3) corner normals by VRML's creaseAngle rule.

    Per corner: the area-weighted sum of the normals of the faces at its vertex that are
    within ``crease`` radians of its own face's normal (0: flat faces; >= pi: smooth).
    """
    a, b, c = (points[vertex[:, i]] for i in range(3))
    area_normal = np.cross(b - a, c - a)
    unit = area_normal / np.maximum(np.linalg.norm(area_normal, axis=1), 1e-300)[:, None]
    n_tri = len(vertex)
    if crease <= 0:
        return np.repeat(unit[:, None, :], 3, axis=1)
    corner_vertex = vertex.ravel()
    corner_face = np.repeat(np.arange(n_tri), 3)
    order = np.argsort(corner_vertex, kind="stable")
    counts = np.bincount(corner_vertex, minlength=len(points))
    if crease >= np.pi or int((counts.astype(np.int64) ** 2).sum()) > MAX_CREASE_PAIRS:
        smooth = np.zeros_like(points)
        np.add.at(smooth, corner_vertex, np.repeat(area_normal, 3, axis=0))
        return smooth[vertex]
    # every corner against every corner of its vertex: (corner, partner) pairs
    group_start = (np.cumsum(counts) - counts)[corner_vertex]
    degree = counts[corner_vertex]
    left = np.repeat(np.arange(len(corner_vertex)), degree)
    offset = np.arange(len(left)) - np.repeat(np.cumsum(degree) - degree, degree)
    right_face = corner_face[order[group_start[left] + offset]]
    cos_between = np.einsum("ij,ij->i", unit[corner_face[left]], unit[right_face])
    near = cos_between >= np.cos(crease) - 1e-9
    summed = np.zeros((len(corner_vertex), 3))
    np.add.at(summed, left[near], area_normal[right_face[near]])
    return summed.reshape(n_tri, 3, 3)


def triangle_set(node: Node):
    """(points, faces, normals) of an IndexedTriangleSet, or None."""
    fields = node.fields
    points = _points(fields.get("coord"), "point")
    index = np.asarray(fields.get("index", np.zeros(0)), dtype=np.int64).ravel()
    if points is None or index.size < 3:
        return None
    vertex = index[: index.size // 3 * 3].reshape(-1, 3)
    if not fields.get("ccw", True):
        vertex = vertex[:, [0, 2, 1]]
    if vertex.min() < 0 or vertex.max() >= len(points):
        raise ValueError(f"index out of range at the IndexedTriangleSet on line {node.line}")
    vectors = _points(fields.get("normal"), "vector")
    if vectors is not None and len(vectors) == len(points) and fields.get("normalPerVertex", True):
        normals = vectors[vertex]
    else:
        normals = crease_normals(points, vertex, np.pi)
    return _unique_corners(points, vertex, normals)


def _unique_corners(points: np.ndarray, vertex: np.ndarray, normals: np.ndarray):
    """Points, faces and normals with one vertex per distinct (position, normal) corner."""
    unit = normals.reshape(-1, 3)
    unit = unit / np.maximum(np.linalg.norm(unit, axis=1), 1e-300)[:, None]
    key = np.column_stack([vertex.ravel(), np.round(unit * 1e6).astype(np.int64)])
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    return points[vertex.ravel()[first]], inverse.reshape(-1, 3), unit[first]


def _merge(parts) -> pv.PolyData:
    points, faces, normals, part_ids, two_sided, offset = [], [], [], [], [], 0
    for part, (p, f, n, loose) in enumerate(parts):
        points.append(p)
        faces.append(f + offset)
        normals.append(n)
        part_ids.append(np.full(len(f), part, dtype=np.int32))
        two_sided.append(np.full(len(f), loose, dtype=np.uint8))
        offset += len(p)
    tri = np.vstack(faces)
    mesh = pv.PolyData(np.vstack(points), np.hstack([np.full((len(tri), 1), 3), tri]).ravel())
    mesh.point_data["Normals"] = np.vstack(normals)
    mesh.cell_data["part_id"] = np.concatenate(part_ids)
    mesh.cell_data["two_sided"] = np.concatenate(two_sided)
    return mesh
