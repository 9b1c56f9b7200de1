"""Every malformed map gives a MapError naming the file and the key or value at fault."""

from __future__ import annotations

import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dronenav.errors import DronenavError
from dronenav.maps import MapError, load_map, load_map_array
from tests.maps.reference import write_yaml


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    Image.fromarray(np.full((4, 6), 255, dtype=np.uint8), "L").save(tmp_path / "ok.png")
    return tmp_path


def _yaml(folder: Path, text: str) -> Path:
    path = folder / "bad.yaml"
    path.write_text(text)
    return path


GOOD = {
    "image": "ok.png",
    "resolution": "0.5",
    "origin": "[0, 0, 0]",
    "negate": "0",
    "occupied_thresh": "0.65",
    "free_thresh": "0.196",
}


def _with(**changes: str | None) -> str:
    keys = {**GOOD, **changes}
    return "".join(f"{k}: {v}\n" for k, v in keys.items() if v is not None)


def test_map_error_is_both_kinds() -> None:
    assert issubclass(MapError, DronenavError) and issubclass(MapError, ValueError)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"nope\.yaml.*not found"):
        load_map(tmp_path / "nope.yaml")


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("", "must be a mapping.*empty"),
        ("- 1\n- 2\n", "must be a mapping.*list"),
        ("just text\n", "must be a mapping.*str"),
        ("image: [unclosed\n", "not valid YAML"),
        (_with(image=None), "missing key 'image'"),
        (_with(resolution=None, negate=None), "missing key 'resolution', 'negate'"),
        (_with(resolution="fast"), "resolution must be a number.*'fast'"),
        (_with(resolution="[1]"), "resolution must be a number"),
        (_with(resolution="true"), "resolution must be a number.*True"),
        (_with(resolution="0"), r"resolution must lie in \[0.001, 1000\] metres per cell, got 0.0"),
        (_with(resolution="-1"), "resolution must lie in"),
        (_with(resolution=".inf"), "resolution must lie in.*inf"),
        (_with(resolution=".nan"), "resolution must lie in.*nan"),
        (_with(origin="[0, 0]"), r"origin must be three numbers.*\[0, 0\]"),
        (_with(origin="[0, 0, 0, 0]"), "origin must be three numbers"),
        (_with(origin="0"), "origin must be three numbers"),
        (_with(origin="[0, a, 0]"), r"origin\[1\] must be a number.*'a'"),
        (_with(origin="[0, .inf, 0]"), "origin must be finite"),
        (_with(negate="2"), "negate must be 0 or 1.*2"),
        (_with(negate="maybe"), "negate must be 0 or 1.*'maybe'"),
        (_with(occupied_thresh="1.5"), r"occupied_thresh must be in \[0, 1\].*1.5"),
        (_with(free_thresh="-0.1"), r"free_thresh must be in \[0, 1\]"),
        (_with(free_thresh="0.7"), "free_thresh.*must be smaller than occupied_thresh"),
        (_with(free_thresh="0.65"), "free_thresh.*must be smaller than occupied_thresh"),
        (_with(occupied_thresh="high"), "occupied_thresh must be a number"),
        (_with(mode="ternary"), "mode must be one of trinary, scale, raw.*'ternary'"),
        (_with(mode="[raw]"), "mode must be one of"),
        (_with(image="''"), "image must not be empty"),
        (_with(image="42"), "image must be a file name.*42"),
        (_with(image="missing.png"), r"missing\.png.*image file not found"),
    ],
)
def test_bad_yaml(folder: Path, text: str, pattern: str) -> None:
    path = _yaml(folder, text)
    with pytest.raises(MapError, match=pattern) as info:
        load_map(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_a_misspelt_key_is_named_with_the_key_it_was_meant_to_be(folder: Path) -> None:
    text = _with(resolution=None) + "resolutoin: 1\n"
    with pytest.raises(MapError) as info:
        load_map(_yaml(folder, text))
    assert str(info.value) == (
        f"{folder / 'bad.yaml'}: unknown key 'resolutoin' (did you mean 'resolution'?); "
        "missing key 'resolution'"
    )


def test_lenient_values_like_ros(folder: Path) -> None:
    # yaml-cpp reads "0.5" and 5e-1 as doubles; negate true/false is accepted; unknown keys
    # are ignored.
    text = _with(resolution='"0.5"', origin="[1e0, -2, 0.0]", negate="true") + "extra: 1\n"
    grid = load_map(_yaml(folder, text))
    assert grid.info.resolution == 0.5
    assert grid.info.origin.position.x == 1.0
    assert grid.data.tolist() == [100] * 24  # negate: white is occupied


def test_absolute_image_path(folder: Path, tmp_path_factory: pytest.TempPathFactory) -> None:
    other = tmp_path_factory.mktemp("elsewhere")
    path = other / "abs.yaml"
    path.write_text(_with(image=str(folder / "ok.png")))
    assert load_map(path).info.width == 6


@pytest.mark.parametrize(
    ("content", "pattern"),
    [
        (b"", "image file is empty"),
        (b"this is not an image at all", "not an image file"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "corrupt or truncated|not an image"),
        (b"P5\n4 4\n255\n\x00\x00", "truncated image"),
        (b"P5\n4\n", "corrupt P5 header"),
        (b"P2\n2 1\n255\n1\n", "truncated image"),
        (b"P2\n2 1\n255\n1 x\n", "not a number"),
        (b"P2\n2 1\n100\n1 200\n", r"outside 0\.\.100"),
        (b"P5\n1 1\n0\n\x00", "maxval must be 1..65535"),
    ],
)
def test_bad_image(tmp_path: Path, content: bytes, pattern: str) -> None:
    (tmp_path / "img.png").write_bytes(content)
    path = write_yaml(tmp_path, "img.png")
    with pytest.raises(MapError, match=pattern) as info:
        load_map(path)
    assert "img.png" in str(info.value) and str(path) in str(info.value)


def test_truncated_png(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    Image.fromarray(rng.integers(0, 256, (64, 64), dtype=np.uint8), "L").save(tmp_path / "t.png")
    data = (tmp_path / "t.png").read_bytes()
    (tmp_path / "t.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(MapError, match=r"t\.png.*(corrupt or truncated|truncated)"):
        load_map(write_yaml(tmp_path, "t.png"))


def test_image_is_a_folder(tmp_path: Path) -> None:
    (tmp_path / "dir.png").mkdir()
    with pytest.raises(MapError, match=r"dir\.png.*is a folder"):
        load_map(write_yaml(tmp_path, "dir.png"))


def _bomb_png(path: Path, width: int, height: int) -> None:
    """A valid-looking PNG header claiming a huge size, with almost no data."""
    import struct

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress(b"\x00" * 1000)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
    )


def test_pixel_limit(tmp_path: Path) -> None:
    Image.fromarray(np.zeros((30, 40), dtype=np.uint8), "L").save(tmp_path / "p.png")
    path = write_yaml(tmp_path, "p.png")
    with pytest.raises(MapError, match=r"40 x 30 = 1200 pixels, over the limit of 1000"):
        load_map(path, max_pixels=1000)
    assert load_map_array(path, max_pixels=1200).cells.shape == (30, 40)


# Just over 100 MP: Pillow only warns (and our limit refuses); 400 MP: Pillow refuses too.
@pytest.mark.parametrize("side", [10_000, 20_000])
def test_decompression_bomb_no_warning(tmp_path: Path, side: int) -> None:
    _bomb_png(tmp_path / "bomb.png", side + 1, side)
    path = write_yaml(tmp_path, "bomb.png")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Pillow's DecompressionBombWarning must not leak
        with pytest.raises(MapError, match=r"bomb\.png.*(over the limit|pixel limit)"):
            load_map(path)


def test_pnm_pixel_limit(tmp_path: Path) -> None:
    (tmp_path / "big.pgm").write_bytes(b"P5\n100000 100000\n255\n\x00")
    with pytest.raises(MapError, match="over the limit"):
        load_map(write_yaml(tmp_path, "big.pgm"))


def test_unknown_flavor(folder: Path) -> None:
    with pytest.raises(MapError, match="unknown map flavor 'ros3'"):
        load_map(_yaml(folder, _with()), flavor="ros3")  # type: ignore[arg-type]


@pytest.mark.parametrize("limit", [0, -5, 2.5, True])
def test_bad_pixel_limit(folder: Path, limit: object) -> None:
    with pytest.raises(MapError, match="max_pixels must be a positive integer"):
        load_map(_yaml(folder, _with()), max_pixels=limit)  # type: ignore[arg-type]
