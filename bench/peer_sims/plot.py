"""bench/peers.py --plot: error against time per frame, and the final shapes."""
from __future__ import annotations

from pathlib import Path

import numpy as np

COLORS = {"paper_ros": "#d62728", "paper_ros grid": "#ff9896", "pypbd": "#1f77b4", "newton-vbd": "#2ca02c",
          "newton-style3d": "#9467bd", "pybullet": "#8c564b"}
MARKERS = {"edge_squeeze": "o", "first_sharp_feature": "s", "progressive_crumple": "^"}


def plot(results: list[dict], shapes: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    path.parent.mkdir(parents=True, exist_ok=True)
    ok = [r for r in results if "error" not in r]
    fig, ax = plt.subplots(figsize=(8, 6))
    for r in ok:
        ours = r["sim"] == "paper_ros"
        filled = r["fps"] == 60
        c = COLORS.get(r["label"], "k")
        ax.scatter(r["median_ms"], max(r["c_mean_pct"], 1e-4), marker=MARKERS.get(r["scenario"], "o"),
                   s=(90 if ours else 40) * (1.6 if (r["triangles"] or 0) > 1000 else 1.0),
                   facecolors=c if filled else "none", edgecolors="k" if ours else c, linewidths=1.5 if ours else 1,
                   zorder=3 if ours else 2)
    for label in {r["label"] for r in ok if r.get("sweep")}:
        rs = sorted((r for r in ok if r.get("sweep") and r["label"] == label), key=lambda r: r["median_ms"])
        ax.plot([r["median_ms"] for r in rs], [r["c_mean_pct"] for r in rs], "--", color=COLORS.get(label, "k"),
                lw=1)
        for r in rs:
            ax.annotate(f"it{r['setting'].get('iterations')}", (r["median_ms"], r["c_mean_pct"]), fontsize=7,
                        color=COLORS.get(label, "k"), xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("median ms per frame (one core)")
    ax.set_ylabel("c_mean: mean |l − l0| / l0 over edges and frames (%)")
    ax.set_title("Paper, side by side: error against cost (filled 60 fps, open 30 fps; big ≈1600 tris)")
    for label, c in COLORS.items():
        ax.scatter([], [], color=c, label=label)
    for sc, m in MARKERS.items():
        ax.scatter([], [], marker=m, color="grey", label=sc)
    ax.legend(fontsize=8, loc="best")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    _shapes(ok, shapes, path.with_name(path.stem + "_shapes.png"))


def _shapes(ok: list[dict], shapes: dict, path: Path) -> None:
    """Small multiples: each simulator's final height over the pattern (60 fps, its default setting)."""
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation
    labels = [lb for lb in COLORS if any(r["label"] == lb for r in ok)]
    scen = [s for s in MARKERS if any(r["scenario"] == s for r in ok)]
    cells = {}
    for r in ok:
        if r.get("sweep") or r["fps"] != 60 or (r["triangles"] or 0) > 1000:
            continue
        k = f"{r['label']}|{r['scenario']}|{r['fps']}|{r['triangles']}|"
        hit = [v for s, v in shapes.items() if s.startswith(k)]
        if hit:
            cells[(r["label"], r["scenario"])] = hit[0]
    fig, axes = plt.subplots(len(scen), len(labels), figsize=(2.4 * len(labels), 2.4 * len(scen)), squeeze=False)
    for i, sc in enumerate(scen):
        for j, lb in enumerate(labels):
            ax = axes[i][j]
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_aspect("equal")
            if i == 0:
                ax.set_title(lb, fontsize=9)
            if j == 0:
                ax.set_ylabel(sc, fontsize=8)
            s = cells.get((lb, sc))
            if s is None:
                ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes, fontsize=8)
                continue
            P, F, X = (np.asarray(s[k]) for k in ("P", "F", "X"))
            ax.tripcolor(Triangulation(P[:, 0], P[:, 1], F), X[:, 2] * 1e3, shading="gouraud", cmap="viridis",
                         vmin=0, vmax=25)
            ax.triplot(Triangulation(P[:, 0], P[:, 1], F), lw=0.2, color="w", alpha=0.5)
    fig.suptitle("final height over the pattern (mm, 0–25), 60 fps, ≈200 triangles / ours adaptive", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
