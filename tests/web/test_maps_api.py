"""The page's map API without a socket: upload checks, map folders, saving and reading maps."""

from __future__ import annotations

import base64
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dronenav.maps import load_map_array
from dronenav.web.maps_api import (
    PACKAGED,
    UPLOAD_KEYS,
    USER,
    WebError,
    list_maps,
    map_as_json,
    parse_upload,
    resolve_under,
    save_upload,
    split_map_id,
)
from tests.web.uploads import sample_cells, upload_body


def refusal(body: Any) -> WebError:
    with pytest.raises(WebError) as info:
        parse_upload(body)
    return info.value


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"name": "../escape"}, "name"),
        ({"name": "a/b"}, "name"),
        ({"name": "x.yaml"}, "name"),
        ({"name": ""}, "name"),
        ({"width": 0}, "cells is outside"),
        ({"width": True}, "'width' has the wrong type"),
        ({"resolution": -1}, "resolution"),
        ({"resolution": "1"}, "'resolution' has the wrong type"),
        ({"origin": [0, 0]}, "origin"),
        ({"origin": [0, 0, float("nan")]}, "origin"),
        ({"cells": "@@@"}, "base64"),
        ({"cells": base64.b64encode(b"\x00" * 5).decode()}, "expected 8 x 6"),
        ({"cells": base64.b64encode(b"\x65" * 48).decode()}, "cell (0, 0) is 101"),
        ({"cells": base64.b64encode(b"\xfe" * 48).decode()}, "cell (0, 0) is -2"),
        ({"overwrite": "yes"}, "overwrite"),
    ],
)
def test_bad_uploads_are_refused_by_name(change: dict[str, Any], message: str) -> None:
    body = upload_body(sample_cells()) | change
    with pytest.raises(WebError, match=message.replace("(", r"\(").replace(")", r"\)")) as info:
        parse_upload(body)
    assert info.value.status == 400


def test_resolve_under_stays_inside(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    assert resolve_under(tmp_path, "a/b.yaml") == tmp_path.resolve() / "a" / "b.yaml"
    for bad in ("", "/abs", "a/../..", "a//b", "a\\b", "nul\x00"):
        with pytest.raises(WebError) as info:
            resolve_under(tmp_path, bad)
        assert info.value.status == 403


# One bad value per key, each of a kind the editor could never send.
BAD_VALUES = {
    "name": ["", "../up", "a b", "x.png", 7, None],
    "width": [0, -3, 2.5, "8", True, 3_000_000],
    "height": [0, -1, None, [6], False],
    "resolution": [0, -0.5, float("inf"), "0.5", True],
    "origin": [[0, 0], [0, 0, 0, 0], [0, "1", 0], [0, True, 0], [0, float("nan"), 0], "0 0 0"],
    "cells": [
        "@@@",
        base64.b64encode(b"\x00" * 47).decode(),
        base64.b64encode(b"\xf0" * 48).decode(),
        48,
    ],
    "overwrite": ["yes", 1, None],
    "format": ["jpg", "PNG", 1, None],
}


def test_every_key_has_bad_values() -> None:
    assert set(BAD_VALUES) == set(UPLOAD_KEYS)


@pytest.mark.parametrize(
    ("key", "value"), [(key, value) for key, values in BAD_VALUES.items() for value in values]
)
def test_a_bad_value_is_one_line_naming_its_key(key: str, value: Any) -> None:
    error = refusal(upload_body(sample_cells()) | {key: value})
    assert error.status == 400
    text = str(error)
    assert text.startswith("save map: ")
    assert "\n" not in text
    assert repr(key) in text, text
    # the message names no other key: the first one at fault is the one reported
    others = [k for k in UPLOAD_KEYS if k != key and not {k, key} <= {"width", "height"}]
    assert not [k for k in others if repr(k) in text], text


@pytest.mark.parametrize("key", [k for k in UPLOAD_KEYS if k not in ("overwrite", "format")])
def test_a_missing_key_is_named(key: str) -> None:
    body = upload_body(sample_cells())
    del body[key]
    error = refusal(body)
    assert (error.status, str(error)) == (400, f"save map: missing key {key!r}")


def test_overwrite_is_optional_and_false_by_default() -> None:
    upload = parse_upload(upload_body(sample_cells()))
    assert upload.overwrite is False
    assert parse_upload(upload_body(sample_cells(), overwrite=True)).overwrite is True


def test_unknown_keys_and_other_bodies_are_refused() -> None:
    error = refusal(upload_body(sample_cells(), overwite=True))  # a misspelt overwrite
    assert str(error).startswith("save map: unknown key 'overwite'; keys: name, width")
    for body in ([], "walls", None, 3):
        assert str(refusal(body)) == "save map: the body must be a JSON object"


def test_a_good_upload_keeps_the_editor_order() -> None:
    cells = sample_cells()
    upload = parse_upload(upload_body(cells, name="v1.2"))
    assert (upload.name, upload.width, upload.height) == ("v1.2", 8, 6)
    assert upload.resolution == 0.5
    assert upload.origin == (-2.0, -1.5, 0.0)
    assert upload.cells.dtype == np.int8
    assert np.array_equal(upload.cells, cells)  # row 0 is y = 0, the bottom wall
    assert (upload.cells[0] == 100).all()


def test_saving_writes_refuses_to_replace_and_reads_back(tmp_path: Path) -> None:
    maps_dir = tmp_path / "maps"
    cells = sample_cells()
    entry = save_upload(parse_upload(upload_body(cells)), maps_dir)
    assert entry["id"] == "maps/walls.yaml"
    assert entry["root"] == USER
    assert entry["map_url"] == str((maps_dir / "walls.yaml").resolve())
    assert Path(entry["image"]) == maps_dir / "walls.png"
    again = parse_upload(upload_body(np.full_like(cells, 100)))
    with pytest.raises(WebError, match="'walls' already exists") as info:
        save_upload(again, maps_dir)
    assert info.value.status == 409
    as_json = map_as_json(maps_dir / "walls.yaml")
    assert (as_json["width"], as_json["height"], as_json["resolution"]) == (8, 6, 0.5)
    assert as_json["origin"] == [-2.0, -1.5, 0.0]
    assert np.array_equal(
        np.frombuffer(base64.b64decode(as_json["cells"]), dtype=np.int8), cells.ravel()
    )
    save_upload(parse_upload(upload_body(np.full_like(cells, 100), overwrite=True)), maps_dir)
    assert (load_map_array(maps_dir / "walls.yaml").cells == 100).all()


def test_a_dotted_name_is_its_own_map(tmp_path: Path) -> None:
    """ "v1.2" is saved as v1.2.yaml: an existing v1.yaml is another map, not a clash."""
    save_upload(parse_upload(upload_body(sample_cells(), name="v1")), tmp_path)
    entry = save_upload(parse_upload(upload_body(sample_cells(), name="v1.2")), tmp_path)
    assert Path(entry["yaml"]) == tmp_path / "v1.2.yaml"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "v1.2.png",
        "v1.2.yaml",
        "v1.png",
        "v1.yaml",
    ]
    with pytest.raises(WebError, match=re.escape("'v1.2' already exists")):
        save_upload(parse_upload(upload_body(sample_cells(), name="v1.2")), tmp_path)


def test_a_map_that_does_not_load_is_422(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "image: missing.png\nresolution: 0.1\norigin: [0, 0, 0]\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n"
    )
    with pytest.raises(WebError) as info:
        map_as_json(bad)
    assert info.value.status == 422
    assert "missing.png" in str(info.value)
    assert "\n" not in str(info.value)


def test_map_folders_list_yaml_files_two_levels_deep(tmp_path: Path) -> None:
    mine = tmp_path / "mine"
    (mine / "a" / "b").mkdir(parents=True)
    (mine / ".hidden").mkdir()
    for rel in ("top.yaml", "a/mid.yml", "a/b/deep.yaml", ".hidden/h.yaml", ".dot.yaml", "a/x.png"):
        (mine / rel).write_text("image: x.png\n")
    outside = tmp_path / "outside.yaml"
    outside.write_text("image: x.png\n")
    os.symlink(outside, mine / "link.yaml")  # a link out of the folder is not listed
    roots = {USER: mine, PACKAGED: tmp_path / "absent"}
    assert [m["path"] for m in list_maps(roots)] == ["a/mid.yml", "top.yaml"]
    assert [m["path"] for m in list_maps(roots, depth=3)] == [
        "a/b/deep.yaml",
        "a/mid.yml",
        "top.yaml",
    ]
    top = list_maps(roots)[1]
    assert top == {
        "id": "maps/top.yaml",
        "name": "top",
        "root": "maps",
        "path": "top.yaml",
        "map_url": str((mine / "top.yaml").resolve()),
        "file_url": "/maps/maps/top.yaml",
    }


def test_map_ids_name_a_folder_then_a_path(tmp_path: Path) -> None:
    roots = {USER: tmp_path}
    assert split_map_id("maps/a/b.yaml", roots) == tmp_path.resolve() / "a" / "b.yaml"
    with pytest.raises(WebError, match="unknown map folder 'home'; folders: maps") as info:
        split_map_id("home/x.yaml", roots)
    assert info.value.status == 404
    with pytest.raises(WebError) as info:
        split_map_id("maps/../x.yaml", roots)
    assert info.value.status == 403


def test_the_map_shown_is_saved_as_map_saver_writes_it(tmp_path: Path) -> None:
    # a sensed map's values (probabilities 0..100, -1 unknown), as the page's Save map sends them
    cells = sample_cells().copy()
    cells[2, 2], cells[2, 3], cells[2, 4], cells[3, 2] = 20, 40, 80, -1
    upload = parse_upload(upload_body(cells, name="sensed") | {"format": "pgm"})
    assert upload.image_format == "pgm"
    entry = save_upload(upload, tmp_path)
    assert Path(entry["image"]) == tmp_path / "sensed.pgm"
    from PIL import Image

    pixels = np.asarray(Image.open(tmp_path / "sensed.pgm"))[::-1]  # row 0 at the bottom
    # map_saver's trinary: <= 25 % free (254), >= 65 % occupied (0), between and -1 unknown
    assert [int(pixels[2, x]) for x in (2, 3, 4)] == [254, 205, 0]
    assert int(pixels[3, 2]) == 205
    with pytest.raises(WebError, match="'sensed' already exists"):
        save_upload(upload, tmp_path)
    assert parse_upload(upload_body(cells)).image_format == "png"  # the editor's
