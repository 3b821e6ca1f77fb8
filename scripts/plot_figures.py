#!/usr/bin/env python3
"""Render every fig_*.csv under the given directories to a PNG beside it.

Layout convention (docs/design.md): the first column is the x axis (`t`, or `omega` in rad/s for
frequency plots, drawn on a log axis); the other columns are grouped into stacked panels by
their prefix before the first '_' (e.g. `y_k6`, `y_k20` -> panel "y"; `u_k6` -> panel "u").
An optional `<name>.meta` file beside a CSV may hold `key = value` lines: `title`, and
`ylabel.<panel>` for panel labels, `ylim.<panel> = lo, hi` for a panel's y range (the book's
axis, e.g. when a diverging baseline would hide the other curves).
An x-y figure (a trajectory in the plane, e.g. Figures 14.4 and 14.11) says `xy = <px>, <py>` in its
.meta: one panel with the column `<py>_<s>` drawn against `<px>_<s>` for every curve suffix `<s>` the
two panels share, axis labels `ylabel.<px>` / `ylabel.<py>`, ranges `ylim.<px>` / `ylim.<py>`.
"""
import csv
import multiprocessing
import os
import pathlib
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    cols = {h: [float(r[i]) for r in data] for i, h in enumerate(header)}
    return header, cols


def read_meta(path):
    meta = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if "=" in line:
                k, v = line.split("=", 1)
                meta[k.strip()] = v.strip()
    return meta


def render_xy(csv_path, header, cols, meta):
    """The x-y mode (`xy = <px>, <py>` in the .meta; module docstring)."""
    px, py = (v.strip() for v in meta["xy"].split(","))
    fig, ax = plt.subplots(figsize=(6, 6))
    for h in header[1:]:
        if h.startswith(px + "_") and py + h[len(px):] in cols:
            ax.plot(cols[h], cols[py + h[len(px):]], label=h[len(px) + 1:], linewidth=1.2)
    for name, set_label, set_lim in ((px, ax.set_xlabel, ax.set_xlim), (py, ax.set_ylabel, ax.set_ylim)):
        set_label(meta.get("ylabel." + name, name))
        if "ylim." + name in meta:
            set_lim(*(float(v) for v in meta["ylim." + name].split(",")))
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    title = meta.get("title", csv_path.stem.replace("fig_", "Figure ").replace("_", "."))
    fig.suptitle("\n".join(textwrap.wrap(title, max(40, int(fig.get_figwidth() * 10)))))
    fig.tight_layout()
    out = csv_path.with_suffix(".png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def render(csv_path):
    header, cols = read_csv(csv_path)
    xname = header[0]
    panels = {}
    for h in header[1:]:
        panels.setdefault(h.split("_", 1)[0], []).append(h)
    meta = read_meta(csv_path.with_suffix(".meta"))
    if "xy" in meta:
        return render_xy(csv_path, header, cols, meta)
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(7, 2.6 * n + 0.6), sharex=True, squeeze=False)
    for ax, (panel, names) in zip(axes[:, 0], panels.items()):
        for name in names:
            label = name.split("_", 1)[1] if "_" in name else name
            ax.plot(cols[xname], cols[name], label=label, linewidth=1.2)
        if xname in ("omega", "w", "frequency"):
            ax.set_xscale("log")
        ax.set_ylabel(meta.get("ylabel." + panel, panel))
        if "ylim." + panel in meta:
            lo, hi = (float(v) for v in meta["ylim." + panel].split(","))
            ax.set_ylim(lo, hi)
        ax.grid(True, alpha=0.3)
        if len(names) > 1 or "_" in names[0]:
            ax.legend(fontsize=8, loc="best")
    default_xlabel = {"t": "Time, sec", "omega": "Frequency (rad/s)"}.get(xname, xname)
    axes[-1, 0].set_xlabel(meta.get("xlabel", default_xlabel))
    title = meta.get("title", csv_path.stem.replace("fig_", "Figure ").replace("_", "."))
    # long titles wrap instead of running off the figure (the width follows the figure's)
    width = max(40, int(fig.get_figwidth() * 10))
    fig.suptitle("\n".join(textwrap.wrap(title, width)))
    fig.tight_layout()
    out = csv_path.with_suffix(".png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv):
    dirs = [pathlib.Path(a) for a in argv[1:]] or [pathlib.Path("figures")]
    paths = [p for d in dirs for p in sorted(d.rglob("fig_*.csv"))]
    # one figure is independent of the others: render them in DOBC_PLOT_JOBS processes (default:
    # the CPU count, at most 4), forked after matplotlib is imported (imported once, not per
    # figure); the output (files and the printed list, in order) is the same as one process's
    jobs = int(os.environ.get("DOBC_PLOT_JOBS", "0")) or min(4, os.cpu_count() or 1)
    if jobs > 1 and len(paths) > 1 and "fork" in multiprocessing.get_all_start_methods():
        with multiprocessing.get_context("fork").Pool(min(jobs, len(paths))) as pool:
            for out in pool.imap(render, paths):
                print("rendered", out)
    else:
        for p in paths:
            print("rendered", render(p))
    count = len(paths)
    print(f"{count} figure(s) rendered")
    return 0 if count > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
