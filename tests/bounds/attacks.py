"""The hostile inputs the bound tests replay: each one cost minutes, gigabytes or a traceback
before the bounds of :mod:`dronenav.inputs` existed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

#: A "billion laughs" for YAML: 9 levels of 9 aliases, about 390 million strings once expanded.
ALIAS_BOMB = "".join(
    [
        'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n',
        *(
            f"{name}: &{name} [{','.join([f'*{prev}'] * 9)}]\n"
            for prev, name in zip("abcdefgh", "bcdefghi", strict=True)
        ),
    ]
)

#: :data:`ALIAS_BOMB` on one line (flow style), as a command-line value could carry it.
FLOW_BOMB = (
    '[&a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"], '
    + ", ".join(
        f"&{name} [{','.join([f'*{prev}'] * 9)}]"
        for prev, name in zip("abcdefgh", "bcdefghi", strict=True)
    )
    + "]"
)

#: What a map YAML file needs besides the key under attack.
MAP_KEYS = {
    "image": "ok.png",
    "resolution": "1.0",
    "origin": "[0, 0, 0]",
    "negate": "0",
    "occupied_thresh": "0.65",
    "free_thresh": "0.196",
}


def map_yaml(folder: Path, name: str = "attack.yaml", **values: str) -> Path:
    """A map YAML file (with a 4 x 3 image ``ok.png`` beside it) whose keys are
    :data:`MAP_KEYS` with ``values`` put in place (raw YAML text)."""
    Image.fromarray(np.full((3, 4), 254, dtype=np.uint8)).save(folder / "ok.png")
    keys = MAP_KEYS | values
    path = folder / name
    path.write_text("".join(f"{key}: {value}\n" for key, value in keys.items()))
    return path


def bomb_under(key: str) -> str:
    """A map YAML text whose ``key`` is the last level of :data:`ALIAS_BOMB`."""
    others = "".join(f"{k}: {v}\n" for k, v in MAP_KEYS.items() if k != key)
    return ALIAS_BOMB + others + f"{key}: *i\n"
