#!/usr/bin/env python3
"""Pools the touch-downs of roost sim runs (summary.json files, glob patterns): the 2σ ellipse
about the mean with its 95 % interval, the mean, what the vehicle moved on its legs between
first contact and touchdown, and the bundle height error by height (paper Fig. 7)."""
import glob
import json
import math
import sys

import numpy as np


def main(patterns):
    td, contact, vis = [], [], 0
    bins = {}
    for pat in patterns:
        for f in sorted(glob.glob(pat)):
            j = json.load(open(f))
            for s in j["sortie"]:
                td.append((s["touchdown_x_m"], s["touchdown_y_m"]))
                contact.append((s.get("contact_x_m", 0.0), s.get("contact_y_m", 0.0)))
                vis += bool(s["vision"])
            for b in j.get("bundle_height_error", []):
                a = bins.setdefault(b["from_m"], [0, 0.0, 0.0])
                a[0] += b["n"]
                a[1] += b["sum_m"]
                a[2] += b["sum_sq_m2"]
    if len(td) < 2:
        print("fewer than 2 landings")
        return
    p = np.array(td)
    w = np.linalg.eigvalsh(np.cov(p.T))
    ci = 1.96 / math.sqrt(2 * (len(p) - 1))
    print(f"landings {len(p)} (vision {vis}): 2σ {2 * math.sqrt(w[1]):.3f} x {2 * math.sqrt(w[0]):.3f} m "
          f"(±{100 * ci:.0f} %), mean ({p[:, 0].mean():+.3f}, {p[:, 1].mean():+.3f}) m")
    d = p - np.array(contact)
    print(f"moved on the legs after first contact: mean ({d[:, 0].mean():+.3f}, {d[:, 1].mean():+.3f}) m, "
          f"σ ({d[:, 0].std(ddof=1):.3f}, {d[:, 1].std(ddof=1):.3f}) m")
    rows = []
    for k in sorted(bins):
        n, s, sq = bins[k]
        if n >= 20:
            m = s / n
            rows.append(f"{k:.1f} m {2 * math.sqrt(max(0.0, sq / n - m * m)):.3f} (mean {m:+.3f})")
    if rows:
        print("bundle height error 2σ by height: " + "; ".join(rows))


if __name__ == "__main__":
    main(sys.argv[1:])
