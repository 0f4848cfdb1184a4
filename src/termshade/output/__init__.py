"""Terminal output: frames to cells (data), and cells to bytes (escape codes).

Following rich's design, :mod:`.cells` and :mod:`.color` hold data only;
:mod:`.ansi` is the one module that writes escape sequences.
"""

from .ansi import (
    ALT_SCREEN_OFF,
    ALT_SCREEN_ON,
    CURSOR_HIDE,
    CURSOR_SHOW,
    RESET,
    SYNC_BEGIN,
    SYNC_END,
    encode_diff,
    encode_full,
    encode_text,
    sync_begin,
    sync_end,
    wrap_frame,
)
from .cells import (
    RAMP_10,
    RAMP_70,
    Cells,
    cells_ascii,
    cells_braille,
    cells_half,
    luminance,
    pixel_grid,
    ramp_indices,
    to_rgb8,
)
from .color import TRUECOLOR, ColorChoice, decide_color, detect_depth, rgb_to_16, rgb_to_256

__all__ = [
    "ALT_SCREEN_OFF", "ALT_SCREEN_ON", "CURSOR_HIDE", "CURSOR_SHOW", "RESET",
    "SYNC_BEGIN", "SYNC_END", "encode_diff", "encode_full", "encode_text",
    "sync_begin", "sync_end", "wrap_frame",
    "RAMP_10", "RAMP_70", "Cells", "cells_ascii", "cells_braille", "cells_half",
    "luminance", "pixel_grid", "ramp_indices", "to_rgb8",
    "TRUECOLOR", "ColorChoice", "decide_color", "detect_depth", "rgb_to_16", "rgb_to_256",
]
