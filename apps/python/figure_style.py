"""The look shared by granstiff's figures (installed next to the binary as granstiff_figure_style.py):
type large enough to read at the size the report shows a figure, and one γ/Φ0 axis for every plot
against the shear strain."""
import matplotlib
from matplotlib.ticker import FixedLocator, NullLocator

GAMMA_LINEAR_BELOW = 0.05  # γ/Φ0: linear up to here (so that 0 has a place), logarithmic above
GAMMA_TICKS = [0, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20]


def apply():
    matplotlib.rcParams.update({
        "font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 10,
        "xtick.labelsize": 10, "ytick.labelsize": 10, "figure.dpi": 100, "savefig.dpi": 100,
        "legend.framealpha": 0.85, "lines.markersize": 5,
    })


def gamma_axis(ax, values, label="γ/Φ0"):
    """γ/Φ0 on a symmetric-log axis with plain labels at round values only: no tick crowds 0, none is
    negative, and the star point at 0 sits just inside the frame."""
    finite = [v for v in values if v == v]
    top = max(finite + [GAMMA_LINEAR_BELOW])
    ax.set_xscale("symlog", linthresh=GAMMA_LINEAR_BELOW, linscale=0.5)
    ticks = [t for t in GAMMA_TICKS if t <= top * 1.05]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticklabels([f"{t:g}" for t in ticks])
    ax.set_xlim(-0.2 * GAMMA_LINEAR_BELOW, top * 1.3)
    ax.set_xlabel(label)


def legend_beside(fig, ax, **kw):
    """The legend right of the axes, outside the data (the figure grows to hold it when saved with
    bbox_inches='tight')."""
    return ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), **kw)
