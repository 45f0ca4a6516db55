"""What the glTF 2.0 binary (.glb) writers share: the container, constants and checks.

A GLB is a 12-byte header, a JSON chunk and an optional BIN chunk (glTF 2.0, section 4.4).
:func:`_write_glb` writes one from a JSON tree and the BIN chunk's bytes in pieces, so a writer
that knows its binary length first never holds the chunk whole; :func:`_read_glb` reads back
the JSON chunk and where the BIN chunk lies, not its bytes. ``struct`` and ``json`` alone: the
terrain, vegetation, water and scene writers build their JSON themselves.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import BinaryIO, Iterable, NamedTuple

__all__ = ["FRAME", "read_glb"]

FRAME = "X east, Y up, Z south (glTF); metres"

_MAGIC = 0x46546C67          # "glTF"
_JSON = 0x4E4F534A           # "JSON"
_BIN = 0x004E4942            # "BIN\0"

# accessor componentType
_UNSIGNED_BYTE = 5121
_UNSIGNED_SHORT = 5123
_UNSIGNED_INT = 5125
_FLOAT = 5126

# bufferView target
_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963


def _check_json(what: str, value) -> dict:
    """``value`` where it is a dict that can be written as JSON (NaN cannot); else ValueError."""
    if not isinstance(value, dict):
        raise ValueError(f"{what}: expected a dict, got {type(value).__name__}")
    try:
        json.dumps(value, allow_nan=False)     # as the file is written: NaN is not JSON
    except (TypeError, ValueError) as error:
        raise ValueError(f"{what}: not JSON-serialisable ({error})") from None
    return value


# --- writing ----------------------------------------------------------------------------------

def _write_glb(path: Path, tree: dict, binary: Iterable, binary_length: int) -> int:
    """Write the GLB (header, JSON chunk, BIN chunk where ``binary_length`` > 0) in pieces; its size.

    ``binary`` yields the BIN chunk's ``binary_length`` bytes as bytes-like pieces, each written
    before the next is asked for; the chunk is padded with zeros to 4 bytes.
    """
    text = json.dumps(tree, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")
    text += b" " * (-len(text) % 4)
    pad = b"\0" * (-binary_length % 4)
    size = 12 + 8 + len(text) + (8 + binary_length + len(pad) if binary_length else 0)
    with open(path, "wb") as stream:
        stream.write(struct.pack("<III", _MAGIC, 2, size))
        stream.write(struct.pack("<II", len(text), _JSON))
        stream.write(text)
        if binary_length:
            stream.write(struct.pack("<II", binary_length + len(pad), _BIN))
            written = 0
            for piece in binary:
                stream.write(piece)
                written += memoryview(piece).nbytes
            if written != binary_length:
                raise RuntimeError(f"{path}: {written} bytes of binary written, {binary_length} announced")
            stream.write(pad)
    return size


class _Layout:
    """The bufferViews of a GLB's one buffer, each starting on a 4-byte boundary, and the pieces
    that fill them, so the buffer's length is known before any of its bytes are made."""

    def __init__(self) -> None:
        self.views: list[dict] = []
        self.length = 0
        self._sources: list[Iterable] = []

    def add(self, byte_length: int, pieces: Iterable, target: int | None = None) -> int:
        """A new view of ``byte_length`` bytes, which ``pieces`` (bytes-like, C-contiguous; an
        iterable only iterated when the file is written) will fill; its index."""
        self.length += -self.length % 4
        self.views.append({"buffer": 0, "byteOffset": self.length, "byteLength": int(byte_length),
                           **({"target": target} if target is not None else {})})
        self._sources.append(pieces)
        self.length += int(byte_length)
        return len(self.views) - 1

    def pieces(self):
        """The buffer's bytes in pieces: each view's at its offset, zeros between.

        Raises RuntimeError where a view's pieces do not add up to its byteLength.
        """
        position = 0
        for index, (view, pieces) in enumerate(zip(self.views, self._sources)):
            if view["byteOffset"] > position:
                yield bytes(view["byteOffset"] - position)
            written = 0
            for piece in pieces:
                piece = memoryview(piece).cast("B")
                written += piece.nbytes
                yield piece
            if written != view["byteLength"]:
                raise RuntimeError(f"bufferView {index}: {written} bytes made, "
                                   f"{view['byteLength']} announced")
            position = view["byteOffset"] + written


class _SharedViews:
    """The bufferViews and accessors of a GLB's one buffer, each stored once per key: the buffer
    de-duplication that the water and vegetation writers share (each keys its views and accessors
    by what must be equal for them to be shared)."""

    def __init__(self) -> None:
        self.layout = _Layout()
        self.accessors: list[dict] = []
        self._views: dict = {}
        self._accessors: dict = {}

    def view(self, key, byte_length: int, pieces: Iterable, target: int | None = None) -> int:
        """The view stored under ``key``; a new one of ``pieces`` (never iterated if ``key`` is known)."""
        if key not in self._views:
            self._views[key] = self.layout.add(byte_length, pieces, target)
        return self._views[key]

    def accessor(self, key, make) -> int:
        """The index of the accessor stored under ``key``; ``make()`` builds a new one."""
        if key not in self._accessors:
            self.accessors.append(make())
            self._accessors[key] = len(self.accessors) - 1
        return self._accessors[key]


# --- reading ----------------------------------------------------------------------------------

class _FileRange(NamedTuple):
    """``length`` bytes of an open file from ``offset`` on."""

    stream: BinaryIO
    offset: int
    length: int


def _read_glb(stream: BinaryIO, size: int, name: str) -> tuple[dict, _FileRange | None]:
    """(JSON chunk parsed, where the first BIN chunk lies or None) of a GLB of ``size`` bytes open
    for reading; only the header, the chunk headers and the JSON chunk are read.

    Raises
    ------
    ValueError
        Where the bytes are not a glTF 2.0 binary: wrong magic, version or lengths, or a first
        chunk that is not JSON.
    """
    if size < 20:
        raise ValueError(f"{name}: {size} bytes is too short for a GLB")
    stream.seek(0)
    header = stream.read(12)
    magic, version, length = struct.unpack("<III", header)
    if magic != _MAGIC:
        raise ValueError(f"{name}: not a GLB (magic {header[:4]!r}, expected b'glTF')")
    if version != 2:
        raise ValueError(f"{name}: GLB container version {version}, expected 2")
    if length != size:
        raise ValueError(f"{name}: the header says {length} bytes, the file has {size}")
    tree, binary, offset, first = None, None, 12, True
    while offset < length:
        if offset + 8 > length:
            raise ValueError(f"{name}: truncated chunk header at byte {offset}")
        stream.seek(offset)
        chunk_length, chunk_type = struct.unpack("<II", stream.read(8))
        start, end = offset + 8, offset + 8 + chunk_length
        if end > length:
            raise ValueError(f"{name}: chunk at byte {offset} runs past the end of the file")
        if first:
            if chunk_type != _JSON:
                raise ValueError(f"{name}: the first chunk is not JSON")
            tree = json.loads(stream.read(chunk_length).decode("utf-8"))
            first = False
        elif chunk_type == _BIN and binary is None:
            binary = _FileRange(stream, start, chunk_length)
        # any other chunk type is to be ignored (glTF 2.0, 4.4.3.3)
        offset = end + (-chunk_length % 4)
    if tree is None:
        raise ValueError(f"{name}: no JSON chunk")
    return tree, binary


def read_glb(path: str | Path):
    """(trimesh.Scene, parsed JSON chunk) of a .glb, for tests and checks.

    Parameters
    ----------
    path : str or pathlib.Path
        The .glb file.

    Returns
    -------
    scene : trimesh.Scene
        The file loaded by trimesh as a scene.
    header : dict
        The parsed JSON chunk (the glTF tree).
    """
    import trimesh

    data = Path(path).read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    header = json.loads(data[20:20 + length])
    return trimesh.load(str(path), force="scene"), header
