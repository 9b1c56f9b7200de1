"""Fuzzing the map loader: any YAML text, any image bytes, any header; a map or one MapError
line, never another exception, and every map that loads lies in the physical ranges."""

from __future__ import annotations

import io
import tempfile
import warnings
from pathlib import Path

import numpy as np
import yaml
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from dronenav.inputs import LINE_CHARS
from dronenav.maps import MapError, geometry_problem, load_map_array
from tests.bounds.attacks import MAP_KEYS
from tests.fuzz.strategies import EXTREME_FLOATS, JSON_VALUES, NASTY_TEXT


def _load(folder: Path, yaml_text: str | bytes, image: bytes | None = None) -> None:
    """Load the map ``yaml_text`` (beside ``image`` as ``ok.png``): it loads within the ranges,
    or fails with one bounded MapError line."""
    path = folder / "fuzz.yaml"
    path.write_bytes(
        yaml_text if isinstance(yaml_text, bytes) else yaml_text.encode("utf-8", "surrogatepass")
    )
    if image is not None:
        (folder / "ok.png").write_bytes(image)
    try:
        loaded = load_map_array(path)
    except MapError as exc:
        text = str(exc)
        assert "\n" not in text and len(text) <= LINE_CHARS + 50, text[:300]
        return
    meta = loaded.metadata
    assert geometry_problem(loaded.width, loaded.height, meta.resolution, meta.origin) is None


def _png(width: int = 4, height: int = 3) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.full((height, width), 254, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


VALUE_TEXT = st.one_of(
    st.sampled_from(["1e-320", "[1e308, 0, 0]", "*a", "&a [1]", "!!python/object:os.system", "{"]),
    EXTREME_FLOATS.map(repr),
    JSON_VALUES.map(lambda v: yaml.safe_dump(v, default_flow_style=True).strip()),
    NASTY_TEXT,
)


@given(st.dictionaries(st.sampled_from([*MAP_KEYS, "mode", "extra", "<<"]), VALUE_TEXT))
def test_map_yaml_values(values: dict[str, str]) -> None:
    keys = MAP_KEYS | values
    text = "".join(f"{key}: {value}\n" for key, value in keys.items())
    with tempfile.TemporaryDirectory() as folder:
        _load(Path(folder), text, _png())


@given(st.binary(max_size=2000) | st.text(max_size=2000).map(str.encode))
def test_map_yaml_bytes(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        _load(Path(folder), data, _png())


def _pnm(magic: bytes, width: int, height: int, maxval: int, body: bytes) -> bytes:
    return magic + f"\n{width} {height}\n{maxval}\n".encode() + body


IMAGES = st.one_of(
    st.binary(max_size=3000),
    st.builds(
        _pnm,
        st.sampled_from([b"P2", b"P3", b"P5", b"P6"]),
        st.integers(-2, 70_000),
        st.integers(-2, 70_000),
        st.integers(-1, 70_000),
        st.binary(max_size=500),
    ),
    st.builds(
        lambda png, cut, flip: bytes(png[:cut]) + bytes([flip]) + bytes(png[cut + 1 :]),
        st.just(_png(16, 9)),
        st.integers(0, 200),
        st.integers(0, 255),
    ),
    st.builds(
        lambda w, h, mode, fmt: _encode(w, h, mode, fmt),
        st.integers(1, 40),
        st.integers(1, 40),
        st.sampled_from(["1", "L", "LA", "P", "RGB", "RGBA", "I;16", "I", "F"]),
        st.sampled_from(["PNG", "BMP", "GIF", "TIFF", "PPM"]),
    ),
)


def _encode(width: int, height: int, mode: str, fmt: str) -> bytes:
    image = Image.new(mode, (width, height))
    buffer = io.BytesIO()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # Pillow on "I" mode PNG
            image.save(buffer, format=fmt)
    except (OSError, ValueError, KeyError):
        return b""
    return buffer.getvalue()


@given(IMAGES, st.sampled_from(["trinary", "scale", "raw"]), st.sampled_from(["0", "1"]))
def test_map_images(image: bytes, mode: str, negate: str) -> None:
    keys = MAP_KEYS | {"mode": mode, "negate": negate}
    text = "".join(f"{key}: {value}\n" for key, value in keys.items())
    with tempfile.TemporaryDirectory() as folder:
        _load(Path(folder), text, image)
