#!/usr/bin/python3
"""Draws the figures of a segflow report from report_data.h5.

segflow (C++) computes every number and writes it to report_data.h5 together with the list of
figures to draw (/figures/name); this script only draws them, one PNG per figure, written to a
temporary name and renamed so a figure is whole or absent. A figure that fails is reported in
the log and skipped; the others are still drawn. Usage: plot_report.py report_data.h5 OUT_DIR
"""
import os
import sys
import traceback

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Okabe-Ito: distinguishable with the common colour-vision deficiencies.
OKABE = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9", "green": "#009E73",
         "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "purple": "#CC79A7"}
LARGE, SMALL = OKABE["blue"], OKABE["vermillion"]
MODEL_COLOUR = {"tanh": OKABE["blue"], "linear": OKABE["vermillion"], "quadratic": OKABE["green"],
                "size": OKABE["orange"], "volume": OKABE["purple"], "monodisperse": "#777777"}
MODEL_STYLE = {"tanh": "-", "linear": "--", "quadratic": "-.", "size": (0, (5, 1, 1, 1, 1, 1)),
               "volume": ":", "monodisperse": (0, (1, 3))}
WIDTH = 10.0  # inches: 1100 px at the dpi below, the report's page width

plt.rcParams.update({"font.size": 11, "axes.titlesize": 11, "legend.fontsize": 9, "figure.dpi": 110,
                     "axes.grid": True, "grid.alpha": 0.3, "savefig.dpi": 110})


def s(x):
    return x.decode() if isinstance(x, bytes) else str(x)


def strings(ds):
    return [s(v) for v in ds[()]]


def overlapping_text(fig):
    """Pairs of text boxes of different axes that overlap once drawn (titles, axis labels, tick
    labels, colour-bar labels): a figure whose labels collide cannot be read."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = []
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label]
        # only the tick labels drawn: matplotlib keeps labels for ticks just outside the view
        for axis, (lo, hi) in ((ax.xaxis, sorted(ax.get_xlim())), (ax.yaxis, sorted(ax.get_ylim()))):
            span = (hi - lo) * 1e-9
            for tick in axis.get_major_ticks():
                if lo - span <= tick.get_loc() <= hi + span and tick.label1.get_visible():
                    texts.append(tick.label1)
        for t in texts:
            if t.get_visible() and t.get_text().strip():
                boxes.append((i, t.get_text(), t.get_window_extent(renderer)))
    clashes = []
    for a in range(len(boxes)):
        for b in range(a + 1, len(boxes)):
            if boxes[a][0] != boxes[b][0] and boxes[a][2].overlaps(boxes[b][2]):
                clashes.append("%r / %r" % (boxes[a][1], boxes[b][1]))
    # a legend that spills over another panel hides that panel's data
    for i, ax in enumerate(fig.axes):
        leg = ax.get_legend()
        if leg is None or not ax.get_visible():
            continue
        extent = leg.get_window_extent(renderer)
        for j, other in enumerate(fig.axes):
            if j != i and other.get_visible() and extent.overlaps(other.get_window_extent(renderer)):
                clashes.append("the legend of panel %d / panel %d" % (i, j))
    return clashes


def save(fig, out_dir, name):
    clashes = overlapping_text(fig)
    if clashes:
        sys.stderr.write("OVERLAP in fig_%s: %s\n" % (name, "; ".join(clashes[:5])))
    final = os.path.join(out_dir, "fig_%s.png" % name)
    tmp = os.path.join(out_dir, ".fig_%s.tmp.png" % name)
    fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, final)


def grid(n, max_cols=3, height=3.6, constrained=False):
    cols = min(n, max_cols)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH, height * rows), squeeze=False, constrained_layout=constrained)
    flat = axes.ravel()
    for ax in flat[n:]:
        ax.set_visible(False)
    return fig, flat[:n]


def panels(h):
    g = h["panels"]
    return sorted((g[k] for k in g), key=lambda p: p.attrs["R"])


def points_of(p):
    pts = p["points"]
    return {k: pts[k][()] for k in pts}


def fig_forces(h, out, name):
    ps = panels(h)
    fig, axes = grid(len(ps))
    for ax, p in zip(axes, ps):
        c = p["c"][()]
        for m, lw in (("tanh", 2.0), ("linear", 1.3), ("quadratic", 1.3)):
            g = p["models"][m]
            ax.plot(c, g["F_l"][()], color=LARGE, ls=MODEL_STYLE[m], lw=lw)
            ax.plot(c, g["F_s"][()], color=SMALL, ls=MODEL_STYLE[m], lw=lw)
        # Eq. 4 on top of the fits: where a species is intruder-like they coincide by construction
        ax.plot(c, p["plateau_l"][()], color="#555555", ls=(0, (1, 1.5)), lw=1.6, zorder=4)
        ax.plot(c, p["balance_s"][()], color="#555555", ls=(0, (1, 1.5)), lw=1.6, zorder=4)
        ax.plot(c, p["plateau_s"][()], color="#999999", ls=(0, (3, 2)), lw=1.3, zorder=4)
        ax.plot(c, p["balance_l"][()], color="#999999", ls=(0, (3, 2)), lw=1.3, zorder=4)
        pt = points_of(p)
        ok = pt["quality_ok"].astype(bool) if len(pt["c_l"]) else np.array([], bool)
        for F, sig, col, mk in (("F_l", "sigma_l", LARGE, "o"), ("F_s", "sigma_s", SMALL, "^")):
            for sel, face in ((ok, col), (~ok, "white")):
                if np.any(sel):
                    ax.errorbar(pt["c_l"][sel], pt[F][sel], yerr=pt[sig][sel], fmt=mk, color=col, mfc=face,
                                ms=6, capsize=3, lw=1.2, zorder=5)
        ax.axhline(1.0, color="#bbbbbb", lw=0.8)
        ax.set_xlim(0, 1)
        ax.set_xlabel("large-species concentration $c_l$ [–]")
        ax.set_ylabel(r"$\hat F_i = F_{\mathrm{seg},i}/(m_i g)$ [–]")
        src = "fitted" if "fit" in s(p.attrs["limits_source"]) else "built-in limits"
        ax.set_title("R = %g (%s: $F_{l0}$ = %.3f, $F_{s0}$ = %.3f)" % (p.attrs["R"], src, p.attrs["F_l0"], p.attrs["F_s0"]))
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=LARGE, marker="o", ls="", label=r"DEM large, $\hat F_l$"),
               Line2D([], [], color=SMALL, marker="^", ls="", label=r"DEM small, $\hat F_s$"),
               Line2D([], [], color="k", marker="o", mfc="white", ls="", label="failed a quality check"),
               Line2D([], [], color="k", ls="-", lw=2, label="tanh (Eq. 5)"),
               Line2D([], [], color="k", ls="--", label="linear"),
               Line2D([], [], color="k", ls="-.", label="quadratic"),
               Line2D([], [], color="#555555", ls=(0, (1, 1.5)), lw=1.6, label=r"Eq. 4, large intruders ($F_{l0}$)"),
               Line2D([], [], color="#999999", ls=(0, (3, 2)), label=r"Eq. 4, small intruders ($F_{s0}$)")]
    fig.legend(handles=handles, loc="lower center", ncol=4, bbox_to_anchor=(0.5, -0.02 - 0.03 * (len(ps) > 3)))
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    save(fig, out, name)


def fig_partition(h, out, name):
    ps = panels(h)
    fig, axes = grid(len(ps))
    for ax, p in zip(axes, ps):
        c = p["c"][()]
        for m in strings(p["model_order"]):
            g = p["models"][m]
            # the model's name only: its fitted parameters are in the forces figure and the tables
            ax.plot(c, g["f_l"][()], color=MODEL_COLOUR[m], ls=MODEL_STYLE[m], lw=1.8, label=m)
        pt = points_of(p)
        if len(pt["c_l"]):
            ax.errorbar(pt["c_l"], pt["c_l"] * pt["F_l"], yerr=pt["c_l"] * pt["sigma_l"], fmt="o", color="k",
                        ms=5, capsize=3, label="DEM, $c_l \\hat F_l$", zorder=5)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_xlabel("large-species concentration $c_l$ [–]")
        ax.set_ylabel("large-species pressure fraction $f_l$ [–]")
        ax.set_title("R = %g" % p.attrs["R"])
        # the lower right is empty (f_l >= c_l for every partition but none): one legend there
        if ax is axes[0]:
            ax.legend(loc="lower right", fontsize=7)
    fig.tight_layout()
    save(fig, out, name)


def fig_flux(h, out, name):
    ps = panels(h)
    fig, axes = grid(len(ps))
    for ax, p in zip(axes, ps):
        c = p["c"][()]
        for m in strings(p["model_order"]):
            G = p["models"][m]["G"][()]
            ax.plot(c, G, color=MODEL_COLOUR[m], ls=MODEL_STYLE[m], lw=1.8, label=m)
            k = int(np.argmax(G))
            if G[k] > 0:
                ax.plot(c[k], G[k], "o", color=MODEL_COLOUR[m], ms=5)
        ax.axvline(0.5, color="#bbbbbb", lw=0.8)
        ax.set_xlim(0, 1)
        ax.set_xlabel("large-species concentration $c_l$ [–]")
        ax.set_ylabel(r"$G(c) = c_l(\hat F_l - 1)$ [–]")
        ax.set_title("R = %g (dots: maximum)" % p.attrs["R"])
        ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, name)


def fig_ccrit(h, out, name):
    g = h["critical"]
    R = g["R"][()]
    fig, (a, b) = plt.subplots(1, 2, figsize=(WIDTH, 5.2))
    a.plot(R, g["builtin_l"][()], color=LARGE, lw=2, label=r"$c_{l,\mathrm{crit}}$, tanh with built-in limits")
    a.plot(R, g["builtin_s"][()], color=SMALL, lw=2, label=r"$c_{s,\mathrm{crit}}$, tanh with built-in limits")
    a.plot(R, g["paper_l"][()], color=LARGE, ls="--", label="paper's correlation, large")
    a.plot(R, g["paper_s"][()], color=SMALL, ls="--", label="paper's correlation, small")
    f = g["fitted"]
    # one point per size ratio and tangential law: filled, the history spring; open, the viscous law
    law = [x.decode() if isinstance(x, bytes) else str(x) for x in f["law"][()]] if "law" in f else ["spring"] * len(f["R"][()])
    # the two laws' points side by side at each R (shifted by +-0.03 in R so their bars do not hide each other)
    Rf = f["R"][()]
    both = np.array([sum(1 for r2 in Rf if abs(r2 - r) < 1e-9) > 1 for r in Rf], dtype=bool)
    offset = np.where(both, 1.0, 0.0)
    shift = {"spring": -0.03 * offset, "viscous": 0.03 * offset}
    for which, face, text in (("spring", None, "tangential spring"), ("viscous", "none", "viscous tangential")):
        k = np.array([x == which for x in law], dtype=bool)
        if not k.any():
            continue
        a.errorbar(f["R"][()][k] + shift[which][k], f["c_l"][()][k], yerr=f["c_l_err"][()][k], fmt="o", color=LARGE, capsize=3, ms=6,
                   mfc=face or LARGE, label="tanh fit to DEM, large (%s)" % text)
        a.errorbar(f["R"][()][k] + shift[which][k], f["c_s"][()][k], yerr=f["c_s_err"][()][k], fmt="^", color=SMALL, capsize=3, ms=6,
                   mfc=face or SMALL, label="tanh fit to DEM, small (%s)" % text)
    a.set_xlabel("size ratio $R = d_l/d_s$ [–]")
    a.set_ylabel(r"critical concentration $c_{i,\mathrm{crit}}$ [–]")
    a.set_ylim(0, 1)
    # below the panels: seven entries would cover the measured points inside
    a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), ncol=2)
    # regime map in (R, c_l): where each species behaves like isolated intruders
    cl, cs = g["builtin_l"][()], g["builtin_s"][()]
    ok = np.isfinite(cl)
    Rm = R[ok]
    b.fill_between(Rm, 0, cl[ok], color=OKABE["sky"], alpha=0.5, lw=0, label="large grains intruder-like")
    b.fill_between(Rm, cl[ok], 1 - cs[ok], color="#dddddd", alpha=0.7, lw=0, label="mixture-like")
    b.fill_between(Rm, 1 - cs[ok], 1, color=OKABE["orange"], alpha=0.45, lw=0, label="small grains intruder-like")
    b.plot(R, g["paper_l"][()], color="k", ls="--", lw=1, label="paper's correlation")
    b.plot(R, 1 - g["paper_s"][()], color="k", ls="--", lw=1)
    for which, face in (("spring", None), ("viscous", "none")):
        k = np.array([x == which for x in law], dtype=bool)
        if k.any():
            b.errorbar(f["R"][()][k] + shift[which][k], f["c_l"][()][k], yerr=f["c_l_err"][()][k], fmt="o", color=LARGE,
                       capsize=3, mfc=face or LARGE)
            b.errorbar(f["R"][()][k] + shift[which][k], 1 - f["c_s"][()][k], yerr=f["c_s_err"][()][k], fmt="^", color=SMALL, capsize=3,
                       mfc=face or SMALL)
    b.set_xlim(R[0], R[-1])
    b.set_ylim(0, 1)
    b.set_xlabel("size ratio $R = d_l/d_s$ [–]")
    b.set_ylabel("large-species concentration $c_l$ [–]")
    b.set_title("regimes (built-in intruder model, R ≤ 3)")
    b.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), ncol=2)
    fig.tight_layout()
    save(fig, out, name)


def band(ax, y, sigma, x, colour, vertical=False):
    """One- and two-sigma bands about y (drawn along x; vertical: y is the abscissa, x the height)."""
    for k, alpha in ((2, 0.12), (1, 0.25)):
        lo, hi = y - k * sigma, y + k * sigma
        if vertical:
            ax.fill_betweenx(x, lo, hi, color=colour, alpha=alpha, lw=0)
        else:
            ax.fill_between(x, lo, hi, color=colour, alpha=alpha, lw=0)


def fig_transport(h, out, name):
    g = h["transport"][name.split("_", 1)[1]]
    c, a, gd = g["c_l"][()], g["alpha"][()], g["shear_rate"][()]
    fig, axes = plt.subplots(1, 3, figsize=(WIDTH * 1.25, 4.0), constrained_layout=True)
    rates = sorted(set(gd))
    cmap = plt.get_cmap("viridis")
    colour = {r: cmap(0.15 + 0.7 * j / max(1, len(rates) - 1)) for j, r in enumerate(rates)}
    ax = axes[0]
    for r in rates:
        col = colour[r]
        for alpha in sorted(set(a[gd == r]), reverse=True):
            sel = (gd == r) & (a == alpha)
            ax.errorbar(c[sel], g["c_d"][()][sel], yerr=g["c_d_se"][()][sel], fmt="o", color=col, ms=5, capsize=2,
                        mfc=col if alpha == 1.0 else "white",
                        label="DEM, $\\dot\\gamma$ = %g/s, $\\alpha$ = %g" % (r, alpha))
        sel = gd == r
        order = np.argsort(c[sel])
        ax.plot(c[sel][order], g["c_d_mu_I"][()][sel][order], color=col, lw=1.3, ls="--",
                label="$\\mu(I)$ form, same I")
    ax.set_xlabel("$c_l$ [–]")
    ax.set_ylabel("drag coefficient $c_d$ [–]")
    ax.set_title("drag")
    ax.legend(fontsize=6)
    ax = axes[1]
    for r in rates:
        for alpha in sorted(set(a[gd == r]), reverse=True):
            sel = (gd == r) & (a == alpha)
            ax.errorbar(c[sel], g["D_scaled"][()][sel], yerr=g["D_scaled_se"][()][sel], fmt="o", color=colour[r], ms=5,
                        capsize=2, mfc=colour[r] if alpha == 1.0 else "white",
                        label="$\\dot\\gamma$ = %g/s" % r if alpha == 1.0 else None)
    ax.axhline(0.042, color="grey", ls="--", lw=1, label="Fan et al. 0.042")
    ax.set_xlabel("$c_l$ [–]")
    ax.set_ylabel("$D / (\\dot\\gamma \\bar d^2)$ [–]")
    ax.set_title("diffusivity, whole bed")
    ax.legend(fontsize=6.5)
    ax = axes[2]
    # each concentration's strongest drive at the lower shear rate
    best = {}
    for k in range(len(c)):
        if gd[k] == rates[0] and (c[k] not in best or a[k] > a[best[c[k]]]):
            best[c[k]] = k
    for j, ck in enumerate(sorted(best)):
        p = g["profile_%d" % best[ck]]
        col = plt.get_cmap("plasma")(0.1 + 0.8 * j / max(1, len(best) - 1))
        ax.errorbar(p["D"][()] * 1e6, p["z"][()] * 1e3, xerr=p["D_se"][()] * 1e6, fmt="o-", color=col, ms=3,
                    capsize=1.5, lw=1, label="$c_l$ = %.2f" % ck)
    ax.set_xlabel("D [$10^{-6}$ m$^2$/s]")
    ax.set_ylabel("height z [mm]")
    ax.set_title("D(z), $\\dot\\gamma$ = %g/s" % rates[0])
    ax.legend(fontsize=6.5)
    save(fig, out, name)


def drag_of(name):
    for d in ("measured", "mu_I", "lueptow"):
        if name.endswith("_" + d):
            return name[: -len(d) - 1], d
    return name, ""


DRAG_STYLE = {"measured": "-", "mu_I": "--", "lueptow": ":"}


def fig_freeseg(h, out, name):
    g = h["free_segregation"][name.split("_", 1)[1]]
    z = g["z"][()] * 1e3
    order = strings(g["order"])
    # every closure with the best drag family present (measured, else mu_I), and tanh with each drag:
    # fifteen curves on one axis cannot be read
    drags = set(drag_of(m)[1] for m in order)
    main = "measured" if "measured" in drags else "mu_I"
    shown = [m for m in order if drag_of(m)[1] == main or drag_of(m)[0] == "tanh"]
    preds = [(m, g["predictions"][m]) for m in shown]
    fig, axes = plt.subplots(1, 3, figsize=(WIDTH * 1.25, 4.6))
    # left: the steady window's profile
    ax = axes[0]
    t0, t1 = g.attrs["steady_from"], g.attrs["steady_to"]
    ax.errorbar(g["steady_c"][()], z, xerr=g["steady_se"][()], fmt="ko", ms=4, capsize=2, label="DEM", zorder=5)
    for m, p in preds:
        closure, drag = drag_of(m)
        t = p["time"][()]
        sel = (t > t0 + 1e-9) & (t <= t1 + 1e-9)
        c, sg = p["c"][()][sel].mean(axis=0), p["c_sigma"][()][sel].mean(axis=0)
        col = MODEL_COLOUR.get(closure, "k")
        ax.plot(c, z, color=col, ls=DRAG_STYLE.get(drag, "-"), lw=1.5, label=s(p.attrs["label"]))
        band(ax, c, sg, z, col, vertical=True)
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("$c_l$ [–], %.0f–%.0f s" % (t0, t1))
    ax.set_ylabel("height z [mm]")
    ax.set_title("steady profile, mean $c_l$ = %.2f" % g.attrs["c_l"] if "c_l" in g.attrs else "steady profile")
    ax.legend(fontsize=6, loc="lower right")
    # middle: segregation index against time
    ax = axes[1]
    ax.errorbar(g["time"][()], g["index"][()], yerr=g["index_se"][()], fmt="ko", ms=3, capsize=1.5, label="DEM")
    for m, p in preds:
        closure, drag = drag_of(m)
        col = MODEL_COLOUR.get(closure, "k")
        t, si, sg = p["time"][()], p["index"][()], p["index_sigma"][()]
        ax.plot(t, si, color=col, ls=DRAG_STYLE.get(drag, "-"), lw=1.4)
        band(ax, si, sg, t, col)
    ax.set_xlabel("time since shear onset [s]")
    ax.set_ylabel("segregation index [–]")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("approach to steady state")
    # right: profiles at several times, DEM against the best-ranked prediction
    ax = axes[2]
    best_name, best = preds[0]
    tw, c, cse = g["time"][()], g["c"][()], g["c_se"][()]
    frames = sorted(set(int(round(k * (len(tw) - 1) / 3)) for k in range(4)))
    cmap = plt.get_cmap("viridis")
    tp, cp = best["time"][()], best["c"][()]
    for j, k in enumerate(frames):
        colr = cmap(j / max(1, len(frames) - 1))
        ax.errorbar(c[k], z, xerr=cse[k], fmt="o", color=colr, ms=3, capsize=1.5, label="DEM, %.1f s" % tw[k])
        i = int(np.argmin(np.abs(tp - tw[k])))
        ax.plot(cp[i], z, color=colr, lw=1.4)
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("$c_l$ [–]")
    ax.set_title("in time: DEM and %s" % s(best.attrs["label"]))
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, out, name)


def runs_of(g):
    return [(m, g["runs"][m]) for m in strings(g["order"])]


def fig_continuum(h, out, name):
    g = h["continuum"][name.split("_", 1)[1]]
    runs = runs_of(g)
    ref = s(g.attrs["reference"])
    two_d = bool(g.attrs["two_d"])
    # 2D maps share a colour bar: constrained layout makes room for it (tight_layout let its label
    # run into the profile panel's axis label)
    fig, axes = grid(len(runs) + 1, max_cols=4, height=3.4, constrained=two_d)
    ref_c = g["runs"][ref]["c"][()]
    if not two_d:
        for ax, (m, r) in zip(axes, runs):
            c, t, z = r["c"][()], r["time"][()], r["z"][()]
            frames = sorted(set(int(round(k * (len(t) - 1) / 4)) for k in range(5)))
            cmap = plt.get_cmap("viridis")
            for j, k in enumerate(frames):
                ax.plot(c[k, 0, :], z * 1e3, color=cmap(j / max(1, len(frames) - 1)), lw=1.6, label="t = %.3g s" % t[k])
            if "band_sigma" in r:
                band(ax, c[-1, 0, :], r["band_sigma"][()][-1, 0, :], z * 1e3, "k", vertical=True)
            ax.set_xlim(-0.02, 1.02)
            ax.set_xlabel("$c_l$ [–]")
            ax.set_ylabel("height z [mm]")
            ax.set_title(m)
            ax.legend(fontsize=7)
        ax = axes[-1]
        for m, r in runs:
            diff = r["c"][()][-1, 0, :] - ref_c[-1, 0, :]
            ax.plot(diff, r["z"][()] * 1e3, color=MODEL_COLOUR.get(m, "k"), ls=MODEL_STYLE.get(m, "-"), lw=1.6, label=m)
            if "band_sigma" in r:  # is the difference larger than what the calibration leaves open?
                band(ax, diff, r["band_sigma"][()][-1, 0, :], r["z"][()] * 1e3, MODEL_COLOUR.get(m, "k"), vertical=True)
        ax.set_xlabel("final $c_l$ − %s [–]" % ref)
        ax.set_ylabel("height z [mm]")
        ax.set_title("difference at the end")
        ax.legend(fontsize=7)
    else:
        # a domain with cells outside it (the tumbler's drum) is drawn masked, to scale
        closed = any("active" in r for _, r in runs)
        for ax, (m, r) in zip(axes, runs):
            c, x, z = r["c"][()], r["x"][()], r["z"][()]
            final = c[-1].T
            if "active" in r:
                final = np.ma.masked_where(r["active"][()].T == 0, final)
            im = ax.pcolormesh(x, z * 1e3, final, cmap="cividis", vmin=0, vmax=1, shading="auto")
            ax.set_title("%s, %s" % (m, "steady" if closed else "t = %.3g s" % r["time"][()][-1]))
            ax.set_xlabel("x [m]")
            if ax is axes[0]:
                ax.set_ylabel("z [mm]")
            if closed:
                ax.set_aspect(1e-3)
        fig.colorbar(im, ax=list(axes[:-1]), label="$c_l$ [–]", shrink=0.8)
        ax = axes[-1]
        for m, r in runs:
            c, z = r["c"][()], r["z"][()]
            col = c.shape[1] // 2 if closed else -1
            ax.plot(c[-1, col, :], z * 1e3, color=MODEL_COLOUR.get(m, "k"), ls=MODEL_STYLE.get(m, "-"), lw=1.6, label=m)
            if "band_sigma" in r:
                band(ax, c[-1, col, :], r["band_sigma"][()][-1, col, :], z * 1e3, MODEL_COLOUR.get(m, "k"), vertical=True)
        ax.set_xlabel("$c_l$, vertical diameter [–]" if closed else "$c_l$, outlet column [–]")
        ax.set_ylabel("z [mm]")
        ax.set_title("final profile through the centre" if closed else "final profile at the last x")
        ax.legend(fontsize=7)
    if not two_d:
        fig.tight_layout()
    save(fig, out, name)


def fig_segindex(h, out, name):
    g = h["continuum"][name.split("_", 1)[1]]
    fig, ax = plt.subplots(figsize=(WIDTH * 0.7, 3.8))
    for m, r in runs_of(g):
        t, si = r["series_time"][()], r["segregation_index"][()]
        keep = t > 0
        ax.plot(t[keep], si[keep], color=MODEL_COLOUR.get(m, "k"), ls=MODEL_STYLE.get(m, "-"), lw=1.8, label=m)
        if "index_sigma" in r:
            band(ax, si[keep], r["index_sigma"][()][keep], t[keep], MODEL_COLOUR.get(m, "k"))
    ax.set_xscale("log")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("segregation index [–]")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(s(g.attrs["name"]))
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, name)


def fig_cost_dem(h, out, name):
    g = h["cost"]["dem"]
    wall, sig, blk, c = (g[k][()] for k in ("wall_seconds", "sigma_l", "block_std_l", "c_l"))
    ok = g["quality_ok"][()].astype(bool) if len(wall) else np.array([], bool)
    fig, ax = plt.subplots(figsize=(WIDTH * 0.7, 3.8))
    ax.plot(wall[ok], sig[ok], "o", color=LARGE, label=r"$\sigma$ of $\hat F_l$ (replicas and autocorrelation)")
    ax.plot(wall[ok], blk[ok], "s", color=OKABE["orange"], mfc="white", label="std of 1 s block means")
    if (~ok).any():
        ax.plot(wall[~ok], sig[~ok], "x", color="0.5", label=r"$\sigma$ of a run that failed a quality check")
    for w, e, cc in zip(wall, sig, c):
        ax.annotate("$c_l$=%.2g" % cc, (w, e), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per DEM point [s]")
    ax.set_ylabel(r"uncertainty of $\hat F_l$ [–]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out, name)


def fig_cost_continuum(h, out, name):
    g = h["cost"]["continuum"]
    tables = [g[k] for k in sorted(g, key=int)]
    fig, axes = grid(len(tables), max_cols=3, height=3.8)
    colours = [OKABE[k] for k in ("blue", "vermillion", "green", "orange", "purple", "sky", "black")]
    markers = "os^Dv<>"
    for ax, t in zip(axes, tables):
        sec, err, par = t["seconds"][()], t["error"][()], t["pareto"][()].astype(bool)
        integ, recon = strings(t["integrator"]), strings(t["reconstruction"])
        ok = np.isfinite(err) & (err > 0) & np.isfinite(sec) & (sec > 0)
        ikeys, rkeys = sorted(set(integ)), sorted(set(recon))
        for i, ik in enumerate(ikeys):
            for j, rk in enumerate(rkeys):
                sel = ok & np.array([a == ik and b == rk for a, b in zip(integ, recon)])
                if np.any(sel):
                    ax.plot(sec[sel], err[sel], markers[j % len(markers)], color=colours[i % len(colours)], ms=5,
                            alpha=0.85, label="%s, %s" % (ik, rk))
        front = ok & par
        if np.any(front):
            order = np.argsort(sec[front])
            ax.plot(sec[front][order], err[front][order], "-", color="k", lw=1.2, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("error (%s) [–]" % (s(t.attrs["error_norm"]) or "vs reference"))
        ax.set_title("%s (%s)" % (s(t.attrs["scene"]), os.path.basename(os.path.dirname(s(t.attrs["file"]))) or "."))
        ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, out, name)


def fig_study_cost(h, out, name):
    g = h["studies"]
    studies = [g[k] for k in sorted(g, key=int) if s(g[k].attrs["kind"]) == "cost"]
    fig, ax = plt.subplots(figsize=(WIDTH * 0.75, 4.2))
    colours = [OKABE[k] for k in ("blue", "vermillion", "green", "orange", "purple", "sky")]
    labelled, texts = {}, {}
    for st in studies:
        dims, sets = strings(st["dimension"]), strings(st["setting"])
        F, sig, bias, wall = (st[k][()] for k in ("F_hat_l", "sigma_l", "bias", "wall_seconds"))
        failed = st["failed"][()].astype(bool)
        for i, dname in enumerate(dict.fromkeys(dims)):
            sel = np.array([d == dname for d in dims]) & ~failed
            if not np.any(sel):
                continue
            order = np.argsort(wall[sel])
            w, e, b = wall[sel][order], sig[sel][order], np.abs(bias[sel][order])
            col = colours[i % len(colours)]
            ax.plot(w, e, "o-", color=col, lw=1.2, label="%s: σ" % dname)
            nz = b > 0
            ax.plot(w[nz], b[nz], "s", color=col, mfc="white", ms=6, label="%s: |bias|" % dname)
            for ww, ee, ss in zip(w, e, np.array(sets)[sel][order]):
                key = (round(float(ww), 6), round(float(ee), 9))
                if key in labelled:  # the scene's own run stands in every dimension: label it once
                    labelled[key] = "the scene as given"
                    continue
                labelled[key] = ss
                texts[key] = ax.annotate(ss, (ww, ee), textcoords="offset points", xytext=(3, 3), fontsize=7, color=col)
    for key, label in labelled.items():
        if label == "the scene as given":
            texts[key].set_text(label)
            texts[key].set_color("k")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per DEM point [s]")
    ax.set_ylabel(r"uncertainty of $\hat F_l$ at $c_l$ = 0.5 [–]")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save(fig, out, name)


DRAW = {"forces": fig_forces, "partition": fig_partition, "flux": fig_flux, "ccrit": fig_ccrit,
        "continuum": fig_continuum, "segindex": fig_segindex, "cost_dem": fig_cost_dem,
        "cost_continuum": fig_cost_continuum, "study_cost": fig_study_cost, "freeseg": fig_freeseg,
        "transport": fig_transport}


def main(argv):
    if len(argv) != 3:
        print(__doc__)
        return 2
    data, out = argv[1], argv[2]
    failed = 0
    with h5py.File(data, "r") as h:
        for name in strings(h["figures"]["name"]):
            key = name if name in DRAW else name.rsplit("_", 1)[0]
            try:
                DRAW[key](h, out, name)
                print("drew fig_%s.png" % name)
            except Exception:  # one bad figure must not cost the others
                failed += 1
                print("FAILED fig_%s.png:" % name)
                traceback.print_exc(file=sys.stdout)
                plt.close("all")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
