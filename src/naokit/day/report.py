"""`DIR/report.html`: one self-contained page about the day (no network: every image is inlined
as a data URI, the style is inline, there is no script).

Per stage: what was done, its status (a failed stage shows its error), its key numbers and the
pictures a person wants to look at - fitness curves and colour clusters of the tuned settings,
field-line overlays before (red) and after (blue) the camera calibration, offsets estimated vs
true (simulator only), the motor currents per joint during the leg sweeps, the walked paths
before and after the calibration (lateral deviation over the walked distance: zoomed on the
path, not the field) - and a table of the 2012 report's own figures next to naokit's.
"""

from __future__ import annotations

import base64
import html
import io
import math
import time
from pathlib import Path
from typing import Any

from naokit.fileio import atomic_write_text, read_json

# The 2012 report's figures (see /work/shared/SEED-MAP.md; section numbers are the report's).
REPORT_FIGURES = [
    ("3.1", "camera settings: evaluations per tuning run", "500 (default (3+9)-EA)", "camera-settings", "evaluations",
     "{:.0f}"),
    ("3.1", "camera settings: robot time per tuning run (about 2 s per evaluation)", "~17 min", "camera-settings",
     "camera_minutes", "{:.1f} min"),
    ("3.2", "camera matrix: near vs far error after calibration", "far fell, near doubled", "camera-matrix",
     ("near_px_before", "near_px_after", "far_px_before", "far_px_after"),
     "near {:.1f} -> {:.3f} px, far {:.1f} -> {:.3f} px"),
    ("3.2", "camera matrix: typical mounting error found", "2-3 deg head pan/tilt", "camera-matrix",
     ("max_true_offset_deg", "max_offset_error_deg"), "hidden errors up to {:.1f} deg, worst error after {:.3f} deg"),
    ("4.3.6", "straight walk deviation, factory calibration", "0.0118 deg/mm", "walk-check",
     "deviation_before_deg_per_mm", "{:.4f} deg/mm"),
    ("4.3.6", "straight walk deviation, after the (semi-)automatic calibration", "0.0019 deg/mm", "walk-check",
     "deviation_after_deg_per_mm", "{:.4f} deg/mm"),
    ("4.3.6", "straight walk deviation, hand calibration", "0.0091 deg/mm", None, None, None),
    ("4.3.3", "leg calibration: joints calibrated", "11 leg motors (no error figure published)", "legs", "rms_all_deg",
     "RMS error {:.2f} deg over all 11"),
]

WHAT = {
    "camera-settings": "An optimiser chose exposure, gain, red/blue white balance and saturation so that the marked "
                       "colours (field green, ball orange, goal yellow and blue, line white, robot red) lie far apart "
                       "(f1 = sum of the pairwise distances of the cluster means in YUV), 100 settings changes with 2 s "
                       "of camera latency each; on the simulator a global search gives the reference optimum.",
    "camera-matrix": "The robot stood at a known spot on the field and swept its head (5 pans at 2 tilts, B-Human's "
                     "sweep), taking top and bottom camera images with the tuned camera settings. The field-line "
                     "points found in the images were matched to the field model's lines, and least squares fitted "
                     "body roll/tilt and roll/tilt/pan of each camera (HULKs' parameters; the robot's yaw on the "
                     "spot is fitted as well).",
    "legs": "The robot stood in the calibration template (feet strapped, torso clamped, arms limp). The sensor method "
            "gave a first estimate; then each leg joint in turn stepped through angles around its offset, forward and "
            "back, and kept the angle of least motor current, with a shrinking range. In a second posture - the same "
            "template with the knees bent - the two knee-bend patterns the straight legs cannot show change the legs' "
            "length: the posture was first adapted until both soles carried load, then the points where a sole "
            "unloads (foot force sensors) were found along the legs' opposite and common patterns and compared with "
            "those of calibrated robots in that posture (simulator).",
    "walk-check": "The robot walked straight across the field several times without and as many times with the leg "
                  "calibration; the deviation is the heading change from the straight line per walked millimetre, "
                  "from the ceiling camera's track (report 4.3.6), averaged over the runs with their spread.",
    "export": "The results were written for naokit and in the files B-Human and HULKs load (conventions: "
              "naokit.export.bhuman / naokit.export.hulks).",
}

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0} td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left;font-size:.92em}
th{background:#f3f3f3} .ok{color:#17803d;font-weight:600} .failed{color:#c0262d;font-weight:600}
.skipped{color:#555;font-weight:600} .notrun{color:#999} img{max-width:100%;border:1px solid #ddd;margin:.3em 0}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(320px,1fr));gap:.6em} .err{background:#fde8e8;padding:.6em;border-left:4px solid #c0262d}
.muted{color:#666;font-size:.9em} code{background:#f5f5f5;padding:0 .2em}
"""


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _img(data: bytes, mime: str, alt: str) -> str:
    return f'<img alt="{_esc(alt)}" src="data:{mime};base64,{base64.b64encode(data).decode()}">'


def _file_img(path: Path, alt: str) -> str:
    if not path.exists():
        return f'<p class="muted">({_esc(path.name)} not found)</p>'
    mime = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}.get(path.suffix.lower(), "image/png")
    return _img(path.read_bytes(), mime, alt)


def _fig_img(fig, alt: str) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return _img(buf.getvalue(), "image/png", alt)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"
    if isinstance(v, list):
        return ", ".join(map(str, v)) if len(v) <= 12 else f"{len(v)} items"
    if isinstance(v, dict):
        return f"{len(v)} values"
    return str(v)


def _numbers_table(numbers: dict, skip: set[str]) -> str:
    rows = [(k, v) for k, v in numbers.items() if k not in skip and not isinstance(v, dict)]
    if not rows:
        return ""
    return "<table>" + "".join(f"<tr><th>{_esc(k)}</th><td>{_esc(_fmt(v))}</td></tr>" for k, v in rows) + "</table>"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _offsets_plot(est: dict, true: dict, title: str, alt: str) -> str:
    """Bars of estimated vs true offsets [deg] and the error per parameter."""
    import numpy as np

    plt = _plt()
    names = [n for n in est if n in true]
    x = np.arange(len(names))
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.2))
    ax[0].bar(x - 0.2, [true[n] for n in names], 0.4, label="true (simulator)", color="#999")
    ax[0].bar(x + 0.2, [est[n] for n in names], 0.4, label="estimated", color="#1f5fd6")
    ax[0].set_ylabel("offset [deg]")
    ax[0].legend(fontsize=8)
    ax[1].bar(x, [est[n] - true[n] for n in names], 0.6, color="#d62728")
    ax[1].set_ylabel("estimated - true [deg]")
    for a in ax:
        a.set_xticks(x)
        a.set_xticklabels(names, rotation=60, ha="right", fontsize=7)
        a.axhline(0, color="k", lw=0.5)
    fig.suptitle(title, fontsize=10)
    return _fig_img(fig, alt)


def _paths_plot(walk: dict) -> str:
    """Lateral deviation [mm] over the walked distance [mm] per run, before vs after."""
    import numpy as np

    plt = _plt()
    fig, ax = plt.subplots(figsize=(10, 3.4))
    colours = {"before": "#d62728", "after": "#1f5fd6"}
    heading = None
    for case, d in walk.get("cases", {}).items():
        for k, run in enumerate(d.get("runs", [])):
            p = np.asarray(run.get("path_mm") or [], dtype=float)
            if len(p) < 2:
                continue
            if heading is None:  # the commanded direction: the report's walk towards -y
                heading = -math.pi / 2
            u = np.array([math.cos(heading), math.sin(heading)])
            v = np.array([-u[1], u[0]])
            rel = p - p[0]
            ax.plot(rel @ u, rel @ v, color=colours.get(case, "k"), lw=1.2, alpha=0.85,
                    label=f"{case} calibration" if k == 0 else None)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("distance along the commanded line [mm]")
    ax.set_ylabel("lateral deviation [mm] (+ = left)")
    ax.legend(fontsize=8)
    ax.set_title("walked paths, zoomed on the path (lateral axis stretched)", fontsize=10)
    return _fig_img(fig, "walked paths before and after the leg calibration")


def _report_table(records: dict) -> str:
    rows = []
    for section, what, theirs, stage, key, fmt in REPORT_FIGURES:
        num = dict(records.get(stage, {}).get("numbers", {})) if stage else {}
        if num.get("true_deg"):
            num.setdefault("max_true_offset_deg", max(abs(v) for v in num["true_deg"].values()))
        if stage is None:
            ours = "not measured (naokit has no hand calibration)"
        elif isinstance(key, tuple):
            vals = [num.get(k) for k in key]
            ours = fmt.format(*vals) if all(isinstance(v, (int, float)) for v in vals) else "-"
        else:
            v = num.get(key)
            ours = fmt.format(v) if isinstance(v, (int, float)) else "-"
        rows.append(f"<tr><td>{_esc(section)}</td><td>{_esc(what)}</td><td>{_esc(theirs)}</td><td>{_esc(ours)}</td></tr>")
    return ("<table><tr><th>report section</th><th>figure</th><th>2012 report</th><th>naokit (this day)</th></tr>"
            + "".join(rows) + "</table>")


def _stage_body(name: str, rec: dict, root: Path, truth: dict | None) -> str:
    n = rec.get("numbers", {})
    parts = []
    if name == "camera-settings":
        parts.append(_numbers_table(n, {"settings"}))
        if n.get("settings"):
            parts.append("<p>tuned settings: <code>" + _esc(", ".join(f"{k}={v}" for k, v in n["settings"].items()))
                         + "</code></p>")
        parts.append(_file_img(root / "camera-settings" / "tune.png", "fitness curves and colour clusters"))
    elif name == "camera-matrix":
        parts.append(_numbers_table(n, {"overlays", "notes", "shots_skipped", "fitted"}))
        parts.append(f"<p>fitted: {_esc(', '.join(n.get('fitted', [])))}</p>")
        if n.get("true_deg") and n.get("estimated_deg"):
            parts.append(_offsets_plot(n["estimated_deg"], n["true_deg"], "camera-matrix offsets (fitted parameterisation)",
                                       "camera offsets estimated vs true"))
        ov = n.get("overlays", [])
        pick = ov[:1] + [o for o in ov if "bottom" in o][:1] + ov[2:3]
        parts.append('<p class="muted">green circles: detected line points; red: the field lines where the uncalibrated '
                     'robot expects them; blue: after the calibration</p><div class="grid">'
                     + "".join(_file_img(root / o, Path(o).stem) for o in dict.fromkeys(pick)) + "</div>")
    elif name == "legs":
        parts.append(_numbers_table(n, {"estimated_deg", "true_deg"}))
        if n.get("true_deg") and n.get("estimated_deg"):
            parts.append(_offsets_plot(n["estimated_deg"], n["true_deg"], "leg encoder offsets, all 11 leg motors",
                                       "leg offsets estimated vs true"))
        parts.append("<p>motor currents per joint during the sweeps:</p>")
        parts.append(_file_img(root / "legs" / "currents.png", "currents per joint during the sweeps"))
    elif name == "walk-check":
        parts.append(_numbers_table(n, set()))
        p = root / "walk_report.json"
        if p.exists():
            parts.append(_paths_plot(read_json(p)))
    elif name == "export":
        files = n.get("exports", {})
        parts.append("<ul>" + "".join(f"<li><b>{_esc(k)}</b>: " + ", ".join(f"<code>{_esc(f)}</code>" for f in v) + "</li>"
                                      for k, v in files.items()) + "</ul>")
    else:
        parts.append(_numbers_table(n, set()))
    return "\n".join(p for p in parts if p)


def write_report(root: Path, truth: dict | None, wall: float, cpu: float) -> Path:
    """Write DIR/report.html from what the day folder holds (finished, failed, missing stages)."""
    from naokit.day.stages import STAGES

    root = Path(root)
    ident = read_json(root / "day.json") if (root / "day.json").exists() else {}
    records = {}
    for s in STAGES:
        p = root / "stages" / f"{s.name}.json"
        try:
            records[s.name] = read_json(p) if p.exists() else {}
        except Exception:  # an unreadable record is shown as such
            records[s.name] = {"status": "failed", "error": f"{p} is unreadable"}
    robot = _esc(ident.get("robot", "?")) + (f", seed {ident['robot_seed']}" if "robot_seed" in ident else "")
    out = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>naokit day - {robot}</title>",
           f"<style>{CSS}</style></head><body>",
           f"<h1>Calibration day of robot {robot}</h1>",
           f"<p class='muted'>written {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; last run "
           f"{wall:.0f} s wall, {cpu:.0f} s CPU; folder <code>{_esc(root)}</code></p>"]
    out.append("<table><tr><th>stage</th><th>status</th><th>wall s</th><th>CPU s</th><th>result</th></tr>")
    for s in STAGES:
        r = records[s.name]
        st = r.get("status", "not run")
        out.append(f"<tr><td><a href='#{s.name}'>{s.name}</a></td><td class='{st.replace(' ', '')}'>{_esc(st)}</td>"
                   f"<td>{r.get('wall_seconds', 0):.1f}</td><td>{r.get('cpu_seconds', 0):.1f}</td>"
                   f"<td>{_esc(r.get('summary', ''))}</td></tr>")
    out.append("</table>")
    out.append("<h2 id='report'>The 2012 report's figures next to naokit's</h2>" + _report_table(records))
    if truth:
        out.append("<p class='muted'>Simulated robot: the hidden factory errors (drawn from the seed) are used only "
                   f"for the 'true' values: venue {truth['venue']['temperature_k']:.0f} K, illuminance "
                   f"x{truth['venue']['illuminance']:.2f}.</p>")
    for s in STAGES:
        r = records[s.name]
        st = r.get("status", "not run")
        out.append(f"<h2 id='{s.name}'>{_esc(s.name)}: {_esc(s.title)}</h2>")
        out.append(f"<p>status: <span class='{st.replace(' ', '')}'>{_esc(st)}</span> - {_esc(r.get('summary', ''))}</p>")
        if st == "failed":
            out.append(f"<p class='err'>{_esc(r.get('error') or 'no reason recorded')}</p>")
        elif st == "ok":
            out.append(f"<p>{_esc(WHAT.get(s.name, ''))}</p>")
            out.append(_stage_body(s.name, r, root, truth))
    out.append("</body></html>")
    path = root / "report.html"
    atomic_write_text(path, "\n".join(out))
    return path
