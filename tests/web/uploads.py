"""Map uploads as the page's editor sends them, for the tests of the map API and of the server."""

from __future__ import annotations

import base64
from typing import Any

import numpy as np


def upload_body(cells: np.ndarray, name: str = "walls", **extra: Any) -> dict[str, Any]:
    height, width = cells.shape
    return {
        "name": name,
        "width": width,
        "height": height,
        "resolution": 0.5,
        "origin": [-2.0, -1.5, 0.0],
        "cells": base64.b64encode(cells.astype(np.int8).tobytes()).decode(),
        **extra,
    }


def sample_cells() -> np.ndarray:
    cells = np.zeros((6, 8), dtype=np.int8)
    cells[0, :] = 100  # the bottom row (y = 0) is a wall
    cells[3, 2:5] = 100
    cells[5, 7] = -1  # top-right corner unknown
    return cells
