#!/usr/bin/python3
"""Figures of a roost sim run (called by `roost report RUN_DIR`, which exports the CSVs first).

Draws, after the paper's figures:
  timeline.png     master state over time with the battery voltage and state of charge (Fig. 10)
  touchdowns.png   touch-down points on the pad with the 2-sigma error ellipse (Fig. 9)
  trajectories.png flown paths from the estimator, top view and height over time
  tag_height.png   the pad's height estimate error against altitude (Figs. 6-7)
and index.html with the run summary. Debian's python3 with python3-matplotlib only.
"""
import csv
import html
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return {}
    head, body = rows[0], rows[1:]
    cols = {}
    for i, name in enumerate(head):
        try:
            cols[name] = np.array([float(r[i]) if r[i] not in ("true", "false") else float(r[i] == "true")
                                   for r in body])
        except ValueError:
            pass
    return cols


def timeline(rep, names, summary):
    ms, hr = rep["master.status"], rep["health.report"]
    fig, ax = plt.subplots(figsize=(12, 4.5))
    t_h = ms["t_s"] / 3600.0
    ax.step(t_h, ms["state"], where="post", color="tab:blue", lw=1.2)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=8)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("master state")
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    if hr:
        ax2.plot(hr["t_s"] / 3600.0, hr["voltage_v"], color="tab:red", lw=0.8, label="pack voltage [V]")
        ax2.plot(hr["t_s"] / 3600.0, hr["v_oc"], color="tab:orange", lw=0.8, alpha=0.8,
                 label="sag-compensated [V]")
        ax2.set_ylabel("voltage [V]")
        ax3 = ax.twinx()
        ax3.spines["right"].set_position(("outward", 55))
        ax3.plot(hr["t_s"] / 3600.0, 100 * hr["soc"], color="tab:green", lw=0.8, label="state of charge [%]")
        ax3.set_ylabel("state of charge [%]")
        ax3.set_ylim(0, 105)
        lines = ax2.get_lines() + ax3.get_lines()
        ax.legend(lines, [l.get_label() for l in lines], loc="lower left", fontsize=8)
    ax.set_title("Master state and battery (%d sorties, %.2f h)" % (summary["sorties"], summary["simulated_s"] / 3600))
    fig.tight_layout()
    fig.savefig("timeline.png", dpi=110)
    plt.close(fig)


def touchdowns(summary):
    pts = np.array([[s["touchdown_x_m"], s["touchdown_y_m"]] for s in summary["sortie"]])
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.add_patch(plt.Rectangle((-0.45, -0.45), 0.9, 0.9, fill=False, color="gray", lw=1.5, label="pad 0.9 m"))
    if len(pts):
        on = np.array([s["on_pad"] for s in summary["sortie"]], dtype=bool)
        ax.scatter(pts[on, 0], pts[on, 1], s=18, color="tab:blue", label="touch-down")
        if (~on).any():
            ax.scatter(pts[~on, 0], pts[~on, 1], s=30, color="tab:red", marker="x", label="off the pad")
    if len(pts) >= 2:
        mean = pts.mean(axis=0)
        cov = np.cov(pts.T)
        w, v = np.linalg.eigh(cov)
        a = np.linspace(0, 2 * math.pi, 200)
        circle = np.stack([np.cos(a), np.sin(a)])
        ell = (v @ np.diag(2 * np.sqrt(np.maximum(w, 0))) @ circle).T + mean
        ax.plot(ell[:, 0], ell[:, 1], color="tab:orange",
                label="2σ ellipse %.3f × %.3f m" % (2 * math.sqrt(max(w[1], 0)), 2 * math.sqrt(max(w[0], 0))))
    lim = max(0.5, float(np.abs(pts).max()) * 1.1 if len(pts) else 0.5)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("east of the pad centre [m]")
    ax.set_ylabel("north of the pad centre [m]")
    ax.set_title("Touch-down points (truth), %d landings" % len(pts))
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig("touchdowns.png", dpi=110)
    plt.close(fig)


def trajectories(rep):
    nav, ms = rep["estimator.nav"], rep["master.status"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1, 1.6]})
    sortie = np.interp(nav["tick"], ms["tick"], ms["sortie"]).round()
    flying = nav["p_WB_m[2]"] > 0.2
    for k in np.unique(sortie[flying]):
        sel = flying & (sortie == k)
        a1.plot(nav["p_WB_m[0]"][sel], nav["p_WB_m[1]"][sel], lw=0.7, label="sortie %d" % k if k <= 8 else None)
    a1.set_aspect("equal")
    a1.set_xlabel("east [m]")
    a1.set_ylabel("north [m]")
    a1.set_title("Flown paths (estimate), top view")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7)
    a2.plot(nav["t_s"] / 60.0, nav["p_WB_m[2]"], lw=0.6)
    a2.set_xlabel("time [min]")
    a2.set_ylabel("height [m]")
    a2.set_title("Height over the campaign")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig("trajectories.png", dpi=110)
    plt.close(fig)


def tag_height(rep):
    pad, nav, ms = rep["vision.pad"], rep["estimator.nav"], rep["master.status"]
    fig, ax = plt.subplots(figsize=(8, 5))
    if pad and nav:
        fresh = (pad["initialised"] > 0) & (pad["age_s"] < 0.06) & (pad["tags_seen"] > 0)
        alt = np.interp(pad["tick"], nav["tick"], nav["p_WB_m[2]"])[fresh]
        z = pad["p_WP_m[2]"][fresh]
        # The pad's height in the estimator's frame carries that sortie's baro offset (the
        # estimator's vertical error, not the camera's); the figure shows the spread of the
        # vision height estimate about its sortie median, which is what the tags contribute.
        sortie = np.interp(pad["tick"], ms["tick"], ms["sortie"]).round()[fresh]
        err = z.copy()
        for k in np.unique(sortie):
            sel = sortie == k
            err[sel] -= np.median(z[sel])
        ax.scatter(alt, err, s=3, alpha=0.4, label="pad height estimate error")
        edges = np.arange(0.0, 6.5, 0.5)
        mids, two_sigma = [], []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (alt >= lo) & (alt < hi)
            if sel.sum() >= 5:
                mids.append(0.5 * (lo + hi))
                two_sigma.append(2 * np.std(err[sel]))
        if mids:
            ax.plot(mids, two_sigma, "o-", color="tab:red", label="2σ per 0.5 m")
            ax.plot(mids, [-x for x in two_sigma], "o-", color="tab:red")
    ax.set_xlabel("vehicle height [m]")
    ax.set_ylabel("pad height estimate − sortie median [m]")
    ax.set_title("Tag bundle height estimate spread against altitude (in flight)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig("tag_height.png", dpi=110)
    plt.close(fig)


def index(summary, run_dir):
    rows = "".join(
        "<tr><td>%d</td><td>%.1f</td><td>%.3f</td><td>%s</td><td>%.0f%% → %.0f%%</td><td>%s</td><td>%s</td></tr>" % (
            s["sortie"], s["flight_s"] / 60, s["miss_m"],
            "%.1f" % (s["charge_s"] / 60) if s["charge_s"] >= 0 else "–",  # no charge after the last landing
            100 * s["soc_takeoff"], 100 * s["soc_landing"],
            "emergency" if s["emergency"] else "GPS fallback" if s["fallback"] else "vision",
            html.escape(s["events"]))
        for s in summary["sortie"])
    e = summary["touchdown_2sigma_m"]
    page = """<!doctype html><html><head><meta charset="utf-8"><title>Roost run %s</title>
<style>body{font-family:sans-serif;margin:2em}td,th{padding:2px 10px;text-align:right}img{max-width:100%%}</style>
</head><body><h1>Roost run <code>%s</code></h1>
<p>%d sorties in %.2f simulated hours (%.0f× real time), %d landed off the pad, %d emergency landings,
%d GPS fallbacks; touch-down 2σ ellipse %.3f × %.3f m; final state <b>%s</b>; digest <code>%s</code>.</p>
<h2>Master state and battery (paper Fig. 10)</h2><img src="timeline.png">
<h2>Touch-down points (paper Fig. 9)</h2><img src="touchdowns.png">
<h2>Trajectories</h2><img src="trajectories.png">
<h2>Tag height error against altitude (paper Figs. 6–7)</h2><img src="tag_height.png">
<h2>Sorties</h2><table><tr><th>sortie</th><th>flight [min]</th><th>miss [m]</th><th>charge [min]</th>
<th>battery</th><th>landing</th><th>events</th></tr>%s</table></body></html>
""" % (html.escape(run_dir), html.escape(run_dir), summary["sorties"], summary["simulated_s"] / 3600,
       summary["speedup"], summary["landed_off_pad"], summary["emergency_landings"], summary["gps_fallbacks"],
       e["major"], e["minor"], html.escape(summary["final_state"]), summary["digest"], rows)
    with open("index.html", "w") as f:
        f.write(page)


def main():
    run_dir = sys.argv[1]
    out = os.path.join(run_dir, "report")
    data = sys.argv[2] if len(sys.argv) > 2 else out  # the CSV exports and names.json
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(data, "names.json")) as f:
        names = json.load(f)["master_states"]
    rep = {ch: read_csv(os.path.join(data, ch + ".csv"))
           for ch in ("master.status", "health.report", "estimator.nav", "vision.pad", "pilots.status")}
    os.chdir(out)
    timeline(rep, names, summary)
    touchdowns(summary)
    trajectories(rep)
    tag_height(rep)
    index(summary, run_dir)


if __name__ == "__main__":
    main()
