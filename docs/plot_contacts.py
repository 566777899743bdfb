#!/usr/bin/python3
"""Plots fingertip height over time with the contacts Algorithm 1 detected (paper §4.2), from
the original variant of a `frethand takes` take:

    /usr/bin/python3 docs/plot_contacts.py TAKE_DIR OUT.png [--start S] [--seconds S]

Per finger (index..little): the captured height (grey; gaps are marker dropouts), the true
height (black), the cleaned IK target height (blue), the true contacts (green band: pad bottom at
most 2 mm above the string top) and the detected contact windows (orange bars).
Needs python3-numpy and python3-matplotlib (Debian).
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("take")
ap.add_argument("out")
ap.add_argument("--start", type=float, default=1.0)
ap.add_argument("--seconds", type=float, default=4.0)
args = ap.parse_args()
d = pathlib.Path(args.take)
h = json.loads((d / "header.json").read_text())
fps = h["capture_fps"]
cap = np.load(d / "capture_fingertips.npy")
truth = np.load(d / "capture_truth_fingertips.npy")
target = np.load(d / "capture_targets.npy")
contacts = np.load(d / "capture_contacts.npy")
string_top = 0.0030  # Fretboard::string_height
lo, hi = int(args.start * fps), int((args.start + args.seconds) * fps)
t = np.arange(cap.shape[0]) / fps
names = ["index", "middle", "ring", "little"]
fig, axes = plt.subplots(4, 1, figsize=(10, 8), sharex=True)
for f, ax in enumerate(axes):
    sl = slice(lo, hi)
    true_contact = truth[:, f, 1] - h["pad_radius"] <= string_top + 0.002
    ax.fill_between(t[sl], 0, 40, where=true_contact[sl], color="tab:green", alpha=0.18,
                    step="mid", label="true contact")
    ax.plot(t[sl], 1e3 * cap[sl, f, 1], color="0.6", lw=1, label="captured")
    ax.plot(t[sl], 1e3 * truth[sl, f, 1], color="k", lw=0.8, label="truth")
    ax.plot(t[sl], 1e3 * target[sl, f, 1], color="tab:blue", lw=1, label="cleaned target")
    for finger, b, e in contacts:
        if finger == f + 1 and e > lo and b < hi:
            ax.plot([t[max(b, lo)], t[min(e, hi) - 1]], [1.0, 1.0], color="tab:orange", lw=5, solid_capstyle="butt",
                    label="detected contact")
    ax.set_ylabel(f"{names[f]}\nheight (mm)")
    ax.set_ylim(0, 40)
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    if f == 0:
        ax.legend(uniq.values(), uniq.keys(), loc="upper right", ncol=5, fontsize=8)
c = h["cleanup"]
axes[0].set_title(f"{h['source']} ({h['kind']}, {h['bpm']:g} BPM, captured at {fps:g} fps): "
                  f"contacts P {c['contact_precision']:.3f} R {c['contact_recall']:.3f}, "
                  f"frames P {c['contact_frame_precision']:.3f} R {c['contact_frame_recall']:.3f}",
                  fontsize=9)
axes[-1].set_xlabel("time (s)")
fig.tight_layout()
fig.savefig(args.out, dpi=90)
print(f"wrote {args.out}")
