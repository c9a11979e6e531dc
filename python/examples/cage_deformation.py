"""2D cage deformation: a grid of points inside a concave cage (a letter C), bound once with
`gbc.Binding`, then moved with the cage (the lower arm bent down, the upper arm lifted).
Writes a PNG with the rest pose and the deformed grid.

    python python/examples/cage_deformation.py [OUT.png]
"""

import sys

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.path import Path

import gbc

# A C-shaped cage, counter-clockwise: outer rim, then the inner rim back.
CAGE = np.array([
    [0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [3.0, 0.8], [2.0, 0.8], [1.0, 0.8],
    [1.0, 2.2], [2.0, 2.2], [3.0, 2.2], [3.0, 3.0], [2.0, 3.0], [1.0, 3.0], [0.0, 3.0],
    [0.0, 2.0], [0.0, 1.0],
])


def deformed_cage() -> np.ndarray:
    """The arms rotate about the spine: the lower one down, the upper one up."""
    V = CAGE.copy()
    for rows, pivot, angle in [(slice(1, 7), (1.0, 0.4), -0.5), (slice(6, 13), (1.0, 2.6), 0.45)]:
        c, s = np.cos(angle), np.sin(angle)
        arm = CAGE[rows] - pivot
        # The farther along the arm, the more it turns (a smooth bend, not a rigid hinge).
        t = np.clip(arm[:, 0] / 2.0, 0, 1)[:, None]
        turned = arm @ np.array([[c, s], [-s, c]])
        V[rows] = pivot + (1 - t) * arm + t * turned
    return V


def grid_lines(spacing: float = 0.1, samples: int = 400):
    """Horizontal and vertical lines through the cage, sampled densely, with NaN outside."""
    inside = Path(np.vstack([CAGE, CAGE[:1]]))
    lines = []
    for c in np.arange(spacing / 2, 3.0, spacing):
        t = np.linspace(0, 3, samples)
        for pts in (np.column_stack([t, np.full_like(t, c)]), np.column_stack([np.full_like(t, c), t])):
            keep = inside.contains_points(pts)
            pts = pts.copy()
            pts[~keep] = np.nan
            lines.append(pts)
    return lines


def main(out: str) -> None:
    lines = grid_lines()
    X = np.vstack(lines)
    finite = np.isfinite(X).all(axis=1)
    coords = gbc.YanSchaefer(CAGE)
    binding = gbc.Binding(coords, X[finite])  # coordinates computed once
    V_new = deformed_cage()
    moved = np.full_like(X, np.nan)
    moved[finite] = binding.deform(V_new)  # any number of poses, each a matrix product

    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2), constrained_layout=True)
    for ax, cage, points, title in [
        (axes[0], CAGE, X, f"rest pose: {finite.sum()} points bound to a {len(CAGE)}-vertex cage"),
        (axes[1], V_new, moved, "deformed: gbc.Binding(YanSchaefer(cage), X).deform(V_new)"),
    ]:
        start = 0
        for line in lines:
            seg = points[start:start + len(line)]
            ax.plot(seg[:, 0], seg[:, 1], "-", color="tab:blue", lw=0.6)
            start += len(line)
        closed = np.vstack([cage, cage[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "-o", color="k", lw=1.5, ms=4)
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlim(-0.3, 3.9)
        ax.set_ylim(-1.6, 4.3)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "cage_deformation.png")
