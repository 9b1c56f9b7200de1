"""Decode map images into the pixel layouts ROS's image readers see.

ROS 1 ``map_server`` reads images with SDL_image 1.2 and averages the *bytes of each pixel* of
the SDL surface; nav2 reads them with GraphicsMagick (16-bit quanta) and averages red, green,
blue (and alpha). :class:`DecodedImage` keeps both views so the two semantics can be reproduced
cell by cell:

- ``sdl``: one byte per channel, as the SDL surface holds it. Grey images have 1 channel, grey
  with alpha is expanded to R=G=B=grey plus alpha (libpng ``gray_to_rgb``), RGB has 3, RGBA 4.
  16-bit PNG samples keep their high byte (libpng ``strip_16``). PGM/PPM samples with a maxval
  below 255 are scaled as SDL_image does, ``v * 255 // maxval``; maxval above 255 (16 bit,
  which SDL_image 1.2 refuses) is reduced with the same formula. A 32-bit BMP keeps its 4th byte
  as a 4th channel, alpha as SDL_image's BMP reader marks it.
- Palette images (PNG, GIF, BMP, PBM) are read by their colours: RGB, or RGBA when the palette
  has transparency. (SDL_image 1.2 would hand map_server the palette *indices*.)
- ``native``: the samples at their own precision (``native_max``) with 1 (grey), 3 (RGB) or
  4 (RGBA) channels, for the nav2 reading.

Pillow decodes everything except PGM/PPM (``P2``, ``P3``, ``P5``, ``P6``), which are parsed here
because Pillow rounds when it rescales a maxval other than 255 and SDL_image truncates.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from dronenav.inputs import file_problem
from dronenav.maps.errors import MapError

if TYPE_CHECKING:
    from PIL import Image

#: Largest image, in pixels, that the loader decodes unless told otherwise (decompression
#: bombs: a tiny compressed file can claim a huge size).
DEFAULT_MAX_PIXELS = 100_000_000

U8 = npt.NDArray[np.uint8]


@dataclass(frozen=True)
class DecodedImage:
    """A decoded image, top row first (image order), in the layouts described in the module.

    Attributes:
        sdl: ``(height, width, channels)`` uint8, the bytes of an SDL_image 1.2 surface.
        sdl_alpha: whether the surface's last channel is an alpha channel (SDL ``Amask``).
        native: ``(height, width, 1|3|4)`` samples at their own precision.
        native_max: the largest sample value of ``native`` (255, 65535 or a PNM maxval).
        native_alpha: whether ``native``'s 4th channel is alpha (GraphicsMagick ``matte``).
    """

    sdl: U8
    sdl_alpha: bool
    native: npt.NDArray[np.uint8] | npt.NDArray[np.uint16]
    native_max: int
    native_alpha: bool

    @property
    def width(self) -> int:
        return int(self.sdl.shape[1])

    @property
    def height(self) -> int:
        return int(self.sdl.shape[0])


def _check_size(path: Path, width: int, height: int, max_pixels: int) -> None:
    if width <= 0 or height <= 0:
        raise MapError(f"{path}: image has no pixels ({width} x {height})")
    if width * height > max_pixels:
        raise MapError(
            f"{path}: image is {width} x {height} = {width * height} pixels, over the limit of "
            f"{max_pixels} pixels (raise max_pixels to load it)"
        )


def decode_image(path: str | Path, max_pixels: int = DEFAULT_MAX_PIXELS) -> DecodedImage:
    """Decode a map image (PNG, PGM/PPM/PBM, BMP, JPEG, GIF, and what else Pillow opens).

    Args:
        path: the image file.
        max_pixels: refuse images with more pixels than this (checked from the header, before
            the pixels are decoded).

    Raises:
        MapError: missing, empty, unreadable, corrupt, truncated or too large image, or a pixel
            format that has no grey reading; the message names the file.
    """
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, int) or max_pixels < 1:
        raise MapError(f"max_pixels must be a positive integer, got {max_pixels!r}")
    path = Path(path)
    problem = file_problem(path)  # a fifo or device would block the read, or never end
    if problem is not None:
        raise MapError(f"{path}: image file {problem}")
    try:
        with path.open("rb") as handle:
            head = handle.read(2)
    except OSError as exc:
        raise MapError(f"{path}: cannot read the image: {exc.strerror}") from None
    if not head:
        raise MapError(f"{path}: image file is empty")
    if head in (b"P2", b"P3", b"P5", b"P6"):
        return _decode_pnm(path, max_pixels)
    return _decode_pillow(path, max_pixels)


# --- Pillow -----------------------------------------------------------------------------------


def _decode_pillow(path: Path, max_pixels: int) -> DecodedImage:
    # Pillow (about 20 ms to import) only for the formats it decodes: PGM/PPM are parsed here
    from PIL import Image, UnidentifiedImageError

    with warnings.catch_warnings():
        # Our own limit replaces Pillow's; its warning must not reach the caller.
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            with Image.open(path) as image:
                _check_size(path, image.width, image.height, max_pixels)
                image.load()
                bmp32 = image.format == "BMP" and _bmp_bits(path) == 32
                return _from_pillow(path, image, bmp32)
        except Image.DecompressionBombError as exc:
            raise MapError(f"{path}: image is over the pixel limit: {exc}") from None
        except UnidentifiedImageError:
            raise MapError(f"{path}: not an image file Pillow can read") from None
        except (OSError, SyntaxError, ValueError, EOFError, IndexError) as exc:
            if isinstance(exc, MapError):
                raise
            raise MapError(f"{path}: corrupt or truncated image: {exc}") from None


def _grey_rgba(grey: U8, alpha: U8) -> U8:
    return np.stack([grey, grey, grey, alpha], axis=-1)


def _from_pillow(path: Path, image: Image.Image, bmp32: bool) -> DecodedImage:
    mode = image.mode
    if mode in ("P", "PA") or (mode == "L" and image.format == "GIF"):
        # Palette images are read by their colours, with alpha when the palette has any.
        has_alpha = mode == "PA" or "transparency" in image.info
        image = image.convert("RGBA" if has_alpha else "RGB")
        mode = image.mode
    if mode == "1":
        image = image.convert("L")
        mode = "L"
    if mode in ("CMYK", "YCbCr", "LAB", "HSV", "RGBX"):
        image = image.convert("RGB")
        mode = "RGB"
    if mode == "La":
        image = image.convert("LA")
        mode = "LA"
    if mode == "RGBa":
        image = image.convert("RGBA")
        mode = "RGBA"

    if mode == "L":
        grey = np.asarray(image, dtype=np.uint8)[..., None]
        if image.format == "JPEG":
            # SDL_image asks libjpeg for RGB output, so a grey JPEG is a 3-byte surface.
            return DecodedImage(np.repeat(grey, 3, axis=2), False, grey, 255, False)
        return DecodedImage(grey, False, grey, 255, False)
    if mode == "LA":
        la = np.asarray(image, dtype=np.uint8)
        rgba = _grey_rgba(la[..., 0], la[..., 1])
        return DecodedImage(rgba, True, rgba, 255, True)
    if mode in ("RGB", "RGBA"):
        pixels = np.asarray(image, dtype=np.uint8)
        has_alpha = mode == "RGBA"
        if bmp32:
            raw, alpha = _bmp32_bytes(path, image.width, image.height)
            return DecodedImage(raw, alpha, pixels, 255, has_alpha)
        return DecodedImage(pixels, has_alpha, pixels, 255, has_alpha)
    if mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        values = np.asarray(image)
        if values.size and (values.min() < 0 or values.max() > 65535):
            raise MapError(f"{path}: {mode} image has samples outside 0..65535")
        wide = values.astype(np.uint16)[..., None]
        # libpng's strip_16 keeps the high byte of each 16-bit sample.
        return DecodedImage((wide >> 8).astype(np.uint8), False, wide, 65535, False)
    raise MapError(f"{path}: unsupported pixel format {mode!r} (use grey, RGB or RGBA)")


def _bmp_bits(path: Path) -> int:
    with path.open("rb") as handle:
        header = handle.read(30)
    if len(header) < 30:
        return 0
    return int.from_bytes(header[28:30], "little")


def _bmp32_bytes(path: Path, width: int, height: int) -> tuple[U8, bool]:
    """The 4 bytes of each pixel of a 32-bit BMP in file order, top row first, and whether
    SDL_image gives the surface an alpha mask.

    SDL_image 1.2 (``IMG_bmp.c``) loads a 32-bit BMP as a 4-byte surface; for ``BI_RGB`` with
    the pixels right after the header its alpha mask is ``0xFF000000`` (the 4th byte), otherwise
    the masks are read from the file. map_server then averages the 4th byte in trinary mode and
    uses it as alpha; Pillow would drop it (``BGRX``).
    """
    data = path.read_bytes()
    offset = int.from_bytes(data[10:14], "little")
    header_size = int.from_bytes(data[14:18], "little")
    stored_height = int.from_bytes(data[22:26], "little", signed=True)
    compression = int.from_bytes(data[30:34], "little")
    if compression == 0 and offset == 14 + header_size:
        alpha_mask = 0xFF000000
    else:
        alpha_mask = int.from_bytes(data[66:70], "little")
    size = width * height * 4
    if len(data) < offset + size:
        raise MapError(f"{path}: truncated BMP: {len(data) - offset} pixel bytes, need {size}")
    pixels = np.frombuffer(data, dtype=np.uint8, count=size, offset=offset)
    pixels = pixels.reshape(height, width, 4)
    # Positive heights store the bottom row first.
    rows = pixels[::-1] if stored_height > 0 else pixels
    return np.ascontiguousarray(rows), alpha_mask != 0


# --- PGM / PPM --------------------------------------------------------------------------------

_TOKEN = re.compile(rb"(?:\s|#[^\r\n]*[\r\n]?)*(\S+)")


def _decode_pnm(path: Path, max_pixels: int) -> DecodedImage:
    data = path.read_bytes()
    magic = data[:2]
    channels = 3 if magic in (b"P3", b"P6") else 1
    pos = 2
    header: list[int] = []
    for name in ("width", "height", "maxval"):
        match = _TOKEN.match(data, pos)
        if match is None or not match.group(1).isdigit():
            raise MapError(f"{path}: corrupt {magic.decode()} header: bad or missing {name}")
        header.append(int(match.group(1)))
        pos = match.end()
    width, height, maxval = header
    _check_size(path, width, height, max_pixels)
    if not 0 < maxval < 65536:
        raise MapError(f"{path}: PNM maxval must be 1..65535, got {maxval}")
    count = width * height * channels
    if magic in (b"P5", b"P6"):
        # Exactly one whitespace byte separates the header from the samples.
        if pos >= len(data) or not data[pos : pos + 1].isspace():
            raise MapError(f"{path}: corrupt {magic.decode()} header: no space after maxval")
        pos += 1
        dtype = np.dtype(np.uint8) if maxval < 256 else np.dtype(">u2")
        need = count * dtype.itemsize
        if len(data) - pos < need:
            raise MapError(
                f"{path}: truncated image: {len(data) - pos} bytes of pixels, need {need}"
            )
        samples = np.frombuffer(data, dtype=dtype, count=count, offset=pos).astype(np.uint16)
    else:
        tokens = re.sub(rb"#[^\r\n]*", b" ", data[pos:]).split()
        if len(tokens) < count:
            raise MapError(f"{path}: truncated image: {len(tokens)} samples, need {count}")
        try:
            values = np.array(tokens[:count]).astype(np.int64)
        except (ValueError, OverflowError):
            raise MapError(f"{path}: corrupt image: a sample is not a number") from None
        if values.size and (values.min() < 0 or values.max() > maxval):
            raise MapError(f"{path}: corrupt image: a sample is outside 0..{maxval}")
        samples = values.astype(np.uint16)
    if samples.size and int(samples.max()) > maxval:
        raise MapError(f"{path}: corrupt image: a sample is above maxval {maxval}")
    samples = samples.astype(np.uint16).reshape(height, width, channels)
    # SDL_image: row[i] = row[i] * 255 / maxval in integer arithmetic (a floor).
    if maxval == 255:
        sdl = samples.astype(np.uint8)
    else:
        sdl = (samples.astype(np.uint32) * 255 // maxval).astype(np.uint8)
    native = sdl if maxval == 255 else samples
    return DecodedImage(sdl, False, native, maxval, False)
