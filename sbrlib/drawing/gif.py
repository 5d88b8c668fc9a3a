"""Episodes as inline animations: frames encoded as GIFs that play once, and two episodes side by
side.

A frame is a uint8 RGB array (H, W, 3), drawn offscreen (Pillow) by a drawing module such as
:mod:`sbrlib.drawing.robot`. Nothing opens a window: :func:`show_gif` returns an
:class:`InlineGif` that a notebook, and the book built from it, shows inline with its alt text
(:func:`image_html`, the ``<img>`` that the precomputed sliders' images use too).

An animation plays once and stays on its last frame, the episode's outcome: a GIF that loops for
ever cannot be stopped (WCAG 2.2.2). The book's pages give each a Pause and a Replay button
(``book/_static/course.js``); in JupyterLab running the cell again replays it.
"""

from __future__ import annotations

import base64
import html
import io

import imageio.v3 as iio
import numpy as np
from PIL import Image, ImageDraw

from sbrlib.core.validation import require_alt_text

GIF_FPS = 25  # frames per second: a robot episode drawn every second 20 ms step plays in real time
_GAP = (255, 255, 255)  # between side-by-side episodes
_TEXT = (0, 0, 0)  # labels


def gif_bytes(frames, fps: float = GIF_FPS) -> bytes:
    """Encode frames (a list of uint8 arrays (H, W, 3), all one size) as a GIF that plays once
    (no looping extension) at ``fps`` frames a second.

    Frames drawn in at most 256 colours (every drawing of the course) are encoded losslessly with
    a palette of exactly those colours, taken from the first, middle and last frames; other
    frames get a median-cut palette of 256 colours made from up to 32 of them.

    Raises:
        ValueError: no frames, or fps outside (0, 100].
    """
    frames = list(frames)
    if not frames:
        raise ValueError("need at least one frame to make a GIF")
    if not 0 < fps <= 100:
        raise ValueError(f"fps must lie in (0, 100], got {fps}")
    palette = _exact_palette(frames) or _adaptive_palette(frames)
    indices = np.stack([np.asarray(Image.fromarray(frame).quantize(
        palette=palette, dither=Image.Dither.NONE)) for frame in frames])
    buffer = io.BytesIO()
    iio.imwrite(buffer, indices, extension=".gif", mode="P", is_batch=True,
                palette=bytes(palette.getpalette()), duration=1000.0 / fps)
    return buffer.getvalue()


def _exact_palette(frames) -> Image.Image | None:
    """A palette of the colours of the first, middle and last frames, or None if over 256."""
    samples = np.concatenate([frames[i].reshape(-1, 3) for i in
                              sorted({0, len(frames) // 2, len(frames) - 1})]).astype(np.uint32)
    packed = np.unique((samples[:, 0] << 16) | (samples[:, 1] << 8) | samples[:, 2])
    if len(packed) > 256:
        return None
    colours = np.stack([packed >> 16, (packed >> 8) & 255, packed & 255], axis=1)
    palette = Image.new("P", (1, 1))
    palette.putpalette(colours.astype(np.uint8).ravel().tolist())
    return palette


def _adaptive_palette(frames) -> Image.Image:
    """A palette of at most 256 colours for up to 32 evenly spaced frames stacked together."""
    picks = np.linspace(0, len(frames) - 1, min(len(frames), 32)).round().astype(int)
    stack = np.concatenate([frames[i] for i in picks], axis=0)
    return Image.fromarray(stack).quantize(colors=256, method=Image.Quantize.MEDIANCUT)


def image_html(data: bytes, mime: str, alt: str) -> str:
    """An ``<img>`` of encoded image bytes (a GIF or PNG file's bytes, ``mime`` its type) as a
    data URI, with ``alt`` escaped, that shrinks to fit its column and keeps its aspect."""
    encoded = base64.b64encode(data).decode("ascii")
    return (f'<img src="data:{mime};base64,{encoded}" alt="{html.escape(alt, quote=True)}" '
            'style="max-width:100%;height:auto">')


class InlineGif:
    """A GIF and the alt text that describes it, shown by Jupyter as ``<img src="data:..."
    alt="...">``.

    The HTML carries the alt text everywhere the output is shown: JupyterLab draws an
    ``image/gif`` output without one, while an HTML output reaches JupyterLab, the book's pages
    and the saved notebook alike.

    Attributes:
        data: the GIF's bytes.
        alt: what the animation shows, for a reader who cannot see it.
    """

    def __init__(self, data: bytes, alt: str):
        self.data, self.alt = data, require_alt_text(alt, "a GIF")

    def _repr_html_(self) -> str:
        return image_html(self.data, "image/gif", self.alt)

    def __repr__(self) -> str:
        return f"InlineGif({len(self.data)} bytes, alt={self.alt!r})"


def show_gif(frames, alt: str, fps: float = GIF_FPS) -> InlineGif:
    """A GIF of the frames that plays once, shown inline as the last expression of a notebook
    cell.

    ``alt`` says what the animation shows (a screen reader reads it; a sighted reader never sees
    it), for example "The robot rocks once and stands upright".

    Raises:
        ValueError: empty alt text, no frames, or fps outside (0, 100].
    """
    require_alt_text(alt, "a GIF")  # before the frames are encoded, not after
    return InlineGif(gif_bytes(frames, fps), alt)


def side_by_side(left_frames, right_frames, labels: tuple[str, str] | None = None,
                 gap: int = 4) -> list[np.ndarray]:
    """Two episodes' frames next to each other; the shorter one holds its last frame.

    ``labels`` are written at the top right of each half. Returns frames of shape
    (H, W_left + gap + W_right, 3), as many as the longer episode.

    Raises:
        ValueError: an episode without frames, or frames of different heights.
    """
    left_frames, right_frames = list(left_frames), list(right_frames)
    if not left_frames or not right_frames:
        raise ValueError("both episodes need at least one frame")
    height = left_frames[0].shape[0]
    if right_frames[0].shape[0] != height:
        raise ValueError(f"frame heights differ: {height} and {right_frames[0].shape[0]}")
    spacer = np.full((height, gap, 3), _GAP, dtype=np.uint8)
    if labels is not None:
        left_frames = [_labelled(frame, labels[0]) for frame in left_frames]
        right_frames = [_labelled(frame, labels[1]) for frame in right_frames]
    count = max(len(left_frames), len(right_frames))
    return [np.concatenate([left_frames[min(i, len(left_frames) - 1)], spacer,
                            right_frames[min(i, len(right_frames) - 1)]], axis=1)
            for i in range(count)]


def _labelled(frame: np.ndarray, label: str) -> np.ndarray:
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    draw.fontmode = "1"  # no anti-aliasing: the label adds one colour, not a ramp of them
    width = draw.textlength(label)
    draw.text((image.width - width - 6, 4), label, fill=_TEXT)
    return np.asarray(image)
