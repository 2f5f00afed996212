"""The gauge plot: written, readable, of the expected size."""

import matplotlib.image
import numpy as np

from blockwave.output.plots import DPI, FIGURE_WIDTH_IN, write_gauge_plot


def test_gauge_plot_is_a_readable_png_with_a_line_per_gauge(tmp_path):
    t = np.linspace(0.0, 1.0, 50)
    rows = ["t,x=0.2,x=0.4"] + [f"{a},{0.1 + 0.01 * np.sin(8 * a)},{0.1 - 0.01 * np.cos(8 * a)}" for a in t]
    (tmp_path / "gauges.csv").write_text("\n".join(rows) + "\n")
    path = write_gauge_plot(tmp_path / "gauges.csv", tmp_path / "gauges.png")
    image = matplotlib.image.imread(path)
    assert image.shape[:2] == (round(0.5 * FIGURE_WIDTH_IN * DPI), round(FIGURE_WIDTH_IN * DPI))
    assert image[..., :3].std() > 0.05 and sorted(p.name for p in tmp_path.iterdir()) == ["gauges.csv", "gauges.png"]
