"""One basis function of a concave polygon: lambda_4(x) for the reflex vertex of an L-shaped
hexagon, on a grid around it (the coordinates are defined everywhere), for mean value
coordinates and the Yan-Schaefer coordinates with c = 1 and c = r (beta = 1): the middle row
of the paper's Figure 7. Writes a PNG.

    python python/examples/basis_function.py [OUT.png]
"""

import sys

import matplotlib.pyplot as plt
import numpy as np

import gbc


def concave_polygon() -> np.ndarray:
    """The concave hexagon of Figure 7 (vertex 4 is the reflex corner)."""
    return np.array([[-0.9, -0.8], [0.9, -0.8], [0.9, 0.8], [0.2, 0.8], [0.1, -0.1], [-0.9, 0.1]])


def main(out: str) -> None:
    V = concave_polygon()
    vertex = 4
    xs = np.linspace(-1.4, 1.4, 281)
    gx, gy = np.meshgrid(xs, xs)
    X = np.column_stack([gx.ravel(), gy.ravel()])

    panels = [
        ("mean value", gbc.MeanValue2d(V)),
        ("Yan-Schaefer, c = 1", gbc.YanSchaefer(V)),
        ("Yan-Schaefer, c = r", gbc.YanSchaefer(V, alpha=1.0)),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(12, 4.3), constrained_layout=True)
    for ax, (title, coords) in zip(axes, panels):
        lam = coords.coordinates(X)[:, vertex].reshape(gx.shape)
        image = ax.imshow(lam, extent=(xs[0], xs[-1], xs[0], xs[-1]), origin="lower",
                          cmap="turbo", vmin=-0.2, vmax=1.0)
        ax.contour(gx, gy, lam, levels=np.arange(-0.2, 1.0, 0.05), colors="k",
                   linewidths=0.4, alpha=0.7)
        closed = np.vstack([V, V[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "k-", lw=1.5)
        ax.plot(*V[vertex], "o", color="crimson", mec="w", ms=8)
        ax.set_title(f"{title}: $\\lambda_{{{vertex}}}$")
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(image, ax=axes, shrink=0.85)
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "basis_function.png")
