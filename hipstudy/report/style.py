"""One look for every report figure: Agg backend, Okabe-Ito palette, class colours, saving.

The Okabe & Ito (2008) palette stays distinguishable under the common colour-vision
deficiencies; response classes get fixed colours so that every class map reads alike.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axis import Axis  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation  # noqa: E402
from PIL import Image  # noqa: E402

from hipstudy.variables import CHAOTIC, PERIODIC, QUASI_PERIODIC, UNRESOLVED  # noqa: E402

OKABE_ITO = (
    "#0072B2",  # blue
    "#E69F00",  # orange
    "#009E73",  # bluish green
    "#D55E00",  # vermillion
    "#CC79A7",  # reddish purple
    "#56B4E9",  # sky blue
    "#F0E442",  # yellow
    "#000000",  # black
)
"""Okabe-Ito colour-blind-safe palette, in the order lines take it."""

CLASS_COLOURS = {
    PERIODIC: "#0072B2",
    QUASI_PERIODIC: "#009E73",
    CHAOTIC: "#D55E00",
    UNRESOLVED: "#F0E442",
    "failed": "#000000",
    "missing": "#FFFFFF",
}
"""Colour of each response class (and of failed / missing cases) in class maps."""

LINE_STYLES = ("-", "--", ":", "-.")
"""Line style per study when studies are compared in one plot."""

CSS_PX_PER_INCH = 96
"""Browser pixels per inch: figures are shown at their size, so every font reads alike."""

DPI = 170
"""Resolution of the saved PNG figures [dots per inch]."""

PNG_COLOURS = 256
"""Palette size of the saved PNGs (see :func:`_quantise`)."""

RC_PARAMS = {
    # Labels come from user data (swept values, study names): a "$" must print as a
    # dollar sign, not start matplotlib mathtext (which raised on unbalanced "$").
    "text.parse_math": False,
    "axes.prop_cycle": matplotlib.cycler(color=OKABE_ITO),
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "legend.frameon": False,
    "image.cmap": "viridis",
    "savefig.dpi": DPI,
    "figure.dpi": 100,
}


SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
MATHTEXT_POWER = re.compile(r"^\$\\mathdefault\{(?P<sign>-?)(?:(?P<mantissa>[0-9.]+)\\times)?"
                            r"(?P<base>[0-9.]+)\^\{(?P<exponent>[-0-9]+)\}\}\$$")


class PlainLogFormatter(LogFormatterSciNotation):
    """Log-axis tick labels as plain text ("10⁻²", "2×10⁰"): the report draws with
    ``text.parse_math`` off (labels are user data), so matplotlib's mathtext labels
    ("$\\mathdefault{10^{2}}$") would print verbatim."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        label = super().__call__(x, pos)
        match = MATHTEXT_POWER.match(label)
        if not match:
            return re.sub(r"[${}]|\\mathdefault", "", label)
        power = match["base"] + match["exponent"].translate(SUPERSCRIPTS)
        sign = "−" if match["sign"] else ""
        return f"{sign}{match['mantissa']}×{power}" if match["mantissa"] else sign + power


def log_scale(axis: Axis) -> None:
    """Put ``axis`` (``ax.xaxis`` or ``ax.yaxis``) on a log scale with plain-text labels."""
    getattr(axis.axes, f"set_{axis.axis_name}scale")("log")
    axis.set_major_formatter(PlainLogFormatter())
    axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False,
                                               minor_thresholds=(2, 0.5)))


def symlog_scale(axis: Axis, linthresh: float) -> None:
    """Put ``axis`` on a symmetric log scale, linear within ±``linthresh``, with plain-text
    labels ("−10³", "0", "10²")."""
    getattr(axis.axes, f"set_{axis.axis_name}scale")("symlog", linthresh=linthresh)
    axis.set_major_formatter(PlainLogFormatter())


@contextmanager
def report_style() -> Iterator[None]:
    """Context in which figures are drawn with the report style."""
    with plt.rc_context(RC_PARAMS):
        yield


def styled(draw: Callable[..., Figure]) -> Callable[..., Figure]:
    """Decorator: run a figure function inside :func:`report_style`."""

    @functools.wraps(draw)
    def wrapper(*args, **kwargs) -> Figure:
        with report_style():
            return draw(*args, **kwargs)

    return wrapper


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure with a constrained layout, not registered with pyplot (nothing to close).

    Draw into it inside :func:`report_style` (or a :func:`styled` function).

    Parameters
    ----------
    width_in, height_in : float
        Figure size [inch].
    """
    return Figure(figsize=(width_in, height_in), layout="constrained")


def save_figure(fig: Figure, path: Path) -> tuple[Path, int]:
    """Save ``fig`` as a PNG at :data:`DPI` (parents created).

    Returns
    -------
    path : pathlib.Path
        The written file.
    width_px : int
        Width to show it at in a browser [CSS px] (its size in inches x 96).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    with report_style():
        fig.savefig(path, dpi=DPI, facecolor="white")
    _quantise(path)
    return path, round(float(fig.get_size_inches()[0]) * CSS_PX_PER_INCH)


def _quantise(path: Path) -> None:
    """Rewrite a PNG with a 256-colour palette (3-4x smaller for line plots).

    Figures use a handful of palette colours plus anti-aliasing and one colour map, so a
    median-cut palette of 256 colours without dithering is visually lossless here and
    keeps a report with dozens of panels at a few MB.
    """
    with Image.open(path) as image:
        palette = image.convert("RGB").quantize(
            colors=PNG_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    palette.save(path, optimize=True)
