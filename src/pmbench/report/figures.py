"""The report's figure builders by name (what :meth:`Page.img` draws, in a
worker process or the main one). Each takes rows of the CSV files and
returns a matplotlib Figure; data lines carry ``gid = "data:<series>"`` so a
test can compare what is drawn with the CSV rows."""

from __future__ import annotations

from .fig_errors import convergence_figure, series  # noqa: F401
from .fig_maps import scaling_figure, stability_figure  # noqa: F401
from .fig_profiles import profile_figure  # noqa: F401
from .figstyle import DPI, png_bytes  # noqa: F401
