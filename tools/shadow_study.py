#!/usr/bin/env python3
"""The shadow study (issue 27, docs/shadows.md): resolution x filter x bias against the traced
truth and against time, with a Pareto chart per scene, and the gallery of failure cases.

    python3 tools/shadow_study.py [--bin build/app/texview] [--out docs/study/shadows] [--quick]

Accuracy is PSNR (ImageMagick's `compare -metric PSNR`, all pixels) of `texview render` against
`texview render --reference --samples N` (the ground truth, shadows by rays to the light and the
disc sampled): it does not depend on the machine's load. Time is `texview bench`'s median_ms on
the frame with shadows, the map drawn once and cached (the viewer's steady state), and separately
the map's own draw time (`shadow_ms` of a frame whose map changes): wall-clock, so on a busy
machine only the ordering is worth reading.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, **kw)


def psnr(a, b):
    r = subprocess.run(["compare", "-metric", "PSNR", a, b, "null:"], capture_output=True, text=True)
    text = (r.stderr or r.stdout).strip().split()[0]
    return float("inf") if text == "inf" else float(text)


def sets(pairs):
    out = []
    for k, v in pairs:
        out += ["--set", f"{k}={v}"]
    return out


def pareto(points):
    """Indices of the points no other point beats in both time (lower) and PSNR (higher)."""
    front = []
    for i, (t, q) in enumerate(points):
        if not any((t2 <= t and q2 >= q) and (t2 < t or q2 > q) for t2, q2 in points):
            front.append(i)
    return front


def chart(path, title, rows, base_ms):
    """An SVG scatter of frame time against PSNR, the Pareto front joined and labelled."""
    w, h, m = 760, 460, 60
    ts = [r["frame_ms"] for r in rows] + [base_ms]
    qs = [r["psnr"] for r in rows]
    t0, t1 = 0, max(ts) * 1.08
    q0, q1 = min(qs) - 1, max(qs) + 1
    X = lambda t: m + (t - t0) / (t1 - t0) * (w - 2 * m)
    Y = lambda q: h - m - (q - q0) / (q1 - q0) * (h - 2 * m)
    colours = {"pcf1": "#d62728", "pcf3": "#1f77b4", "pcf5": "#2ca02c", "poisson5": "#9467bd"}
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="11">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{w/2}" y="20" text-anchor="middle" font-size="14">{title}</text>',
           f'<line x1="{m}" y1="{h-m}" x2="{w-m}" y2="{h-m}" stroke="black"/>',
           f'<line x1="{m}" y1="{m}" x2="{m}" y2="{h-m}" stroke="black"/>',
           f'<text x="{w/2}" y="{h-20}" text-anchor="middle">frame ms with shadows (busy machine: ordering only)</text>',
           f'<text x="18" y="{h/2}" transform="rotate(-90 18 {h/2})" text-anchor="middle">PSNR against the traced truth, dB</text>']
    for k in range(6):
        t = t0 + (t1 - t0) * k / 5
        q = q0 + (q1 - q0) * k / 5
        out.append(f'<text x="{X(t):.1f}" y="{h-m+15}" text-anchor="middle">{t:.0f}</text>')
        out.append(f'<text x="{m-6}" y="{Y(q)+4:.1f}" text-anchor="end">{q:.1f}</text>')
    out.append(f'<line x1="{X(base_ms):.1f}" y1="{m}" x2="{X(base_ms):.1f}" y2="{h-m}" stroke="#888" stroke-dasharray="4 3"/>')
    out.append(f'<text x="{X(base_ms)+4:.1f}" y="{m+10}" fill="#666">no shadows</text>')
    front = sorted(pareto([(r["frame_ms"], r["psnr"]) for r in rows]), key=lambda i: rows[i]["frame_ms"])
    pts = " ".join(f'{X(rows[i]["frame_ms"]):.1f},{Y(rows[i]["psnr"]):.1f}' for i in front)
    out.append(f'<polyline points="{pts}" fill="none" stroke="#444" stroke-width="1.5"/>')
    for i, r in enumerate(rows):
        c = colours.get(r["filter"], "#000")
        size = {0.5: 3, 1.0: 4.5, 2.0: 6}.get(r["bias"], 4)
        out.append(f'<circle cx="{X(r["frame_ms"]):.1f}" cy="{Y(r["psnr"]):.1f}" r="{size}" fill="{c}" fill-opacity="0.75"/>')
        if i in front:
            out.append(f'<text x="{X(r["frame_ms"])+6:.1f}" y="{Y(r["psnr"])-5:.1f}">{r["resolution"]} {r["filter"]} b{r["bias"]:g}</text>')
    ly = m + 10
    for name, c in colours.items():
        out.append(f'<circle cx="{w-m-80}" cy="{ly}" r="4" fill="{c}"/><text x="{w-m-70}" y="{ly+4}">{name}</text>')
        ly += 16
    out.append(f'<text x="{w-m-85}" y="{ly+6}">dot size: bias 0.5/1/2</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


FILTERS = {"pcf1": [("render.shadow.filter", "pcf"), ("render.shadow.kernel", 1)],
           "pcf3": [("render.shadow.filter", "pcf"), ("render.shadow.kernel", 3)],
           "pcf5": [("render.shadow.filter", "pcf"), ("render.shadow.kernel", 5)],
           "poisson5": [("render.shadow.filter", "poisson"), ("render.shadow.kernel", 5)]}


def sweep(bin_, name, scene, extra, out, args, writer):
    size = ["--width", str(args.width), "--height", str(args.height)]
    truth = os.path.join(out, f"{name}_truth.png")
    if not os.path.exists(truth):
        run([bin_, "render", scene, "--reference", "--samples", str(args.samples), "-o", truth, "--threads", "2"] + size + sets(extra))
    base = json.loads(run([bin_, "bench", scene, "--frames", str(args.frames), "--threads", "2"] + size +
                          sets(extra + [("light.shadows", "false")])).stdout)
    plain = os.path.join(out, f"{name}_noshadow.png")
    run([bin_, "render", scene, "-o", plain] + size + sets(extra + [("light.shadows", "false")]))
    base_psnr = psnr(plain, truth)
    print(f"{name}: no shadows {base['median_ms']:.1f} ms, {base_psnr:.2f} dB", flush=True)
    writer.writerow([name, "none", "-", "-", f"{base['median_ms']:.2f}", "", f"{base_psnr:.2f}"])
    rows = []
    for res in args.resolutions:
        for filt, fsets in FILTERS.items():
            for bias in args.biases:
                s = extra + [("render.shadow.resolution", res), ("render.shadow.bias", bias)] + fsets
                img = os.path.join(out, "frame.png")
                run([bin_, "render", scene, "-o", img] + size + sets(s))
                q = psnr(img, truth)
                b = json.loads(run([bin_, "bench", scene, "--frames", str(args.frames), "--threads", "2"] + size + sets(s)).stdout)
                row = {"resolution": res, "filter": filt, "bias": bias, "frame_ms": b["median_ms"],
                       "shadow_ms": b.get("shadow_map_ms", 0.0), "psnr": q}
                rows.append(row)
                writer.writerow([name, res, filt, bias, f"{b['median_ms']:.2f}", f"{row['shadow_ms']:.2f}", f"{q:.2f}"])
                print(f"  {res:5d} {filt:8s} bias {bias:<4g} {b['median_ms']:7.1f} ms  map {row['shadow_ms']:6.1f} ms  {q:6.2f} dB", flush=True)
    chart(os.path.join(out, f"pareto_{name}.svg"), f"{name}: shadow map settings against the truth", rows, base["median_ms"])
    return rows


GALLERY = [
    # name, scene, bad sets, good sets, what it shows
    ("acne", "grazing-floor", [("render.shadow.bias", 0), ("render.shadow.slope_bias", 0), ("render.shadow.normal_offset", 0),
                               ("render.shadow.kernel", 1)], [], "no bias: the floor shadows itself in bands"),
    ("peter-panning", "contact", [("render.shadow.bias", 40), ("render.shadow.slope_bias", 20)], [],
     "too much bias: the shadow comes loose from the box's foot"),
    ("aliasing", "grazing-floor-ball", [("render.shadow.resolution", 128), ("render.shadow.kernel", 1)],
     [("render.shadow.resolution", 2048), ("render.shadow.kernel", 5)], "a grazing light stretches few texels over the floor: staircases"),
    ("leaking", "contact", [("render.shadow.normal_offset", 12), ("render.shadow.kernel", 1)], [],
     "a large normal offset pushes the lookup under the thin slab: light leaks in at the contact"),
    ("pcss-overlap", "overlap", [("render.shadow.kernel", 1), ("light.radius", 0)], [],
     "PCSS with overlapping blockers at two heights: one mean blocker depth for both"),
]


def gallery_scene(kind, path):
    floor = {"name": "floor", "shape": "plane", "segments": 4, "scale": [6, 6, 1],
             "material": {"color": [0.85, 0.85, 0.85], "ka": 1, "kd": 0.85, "ks": 0, "shininess": 8}}
    s = {"camera": {"position": [0, -9, 6], "target": [0, 0, 0.5], "fov_y_deg": 45, "near": 0.1, "far": 60},
         "light": {"position": [3, -2, 9], "ambient": [0.15, 0.15, 0.15], "shadows": True},
         "render": {"shading": "phong", "background": [0.5, 0.55, 0.65]}, "objects": [floor]}
    if kind == "grazing-floor":
        s["light"]["position"] = [-9, 2, 1.2]
    elif kind == "grazing-floor-ball":
        s["light"]["position"] = [-9, 3, 2.0]
        s["objects"].append({"shape": "sphere", "position": [-1, 0.5, 0.8], "scale": [0.8, 0.8, 0.8]})
        s["objects"].append({"shape": "cylinder", "position": [1.5, -0.5, 0.6], "scale": [0.3, 0.3, 0.6],
                             "material": {"color": [0.3, 0.5, 0.8]}})
    elif kind == "contact":
        s["objects"].append({"name": "box", "shape": "cube", "segments": 2, "position": [0, 0, 0.5], "scale": [1, 1, 0.5],
                             "rotation_deg": [0, 0, 25], "material": {"color": [0.8, 0.5, 0.3]}})
        s["objects"].append({"name": "slab", "shape": "cube", "segments": 1, "position": [-2.5, 1.5, 0.05],
                             "scale": [1.2, 1.2, 0.05], "material": {"color": [0.4, 0.6, 0.4]}})
        s["light"]["position"] = [4, -3, 6]
    elif kind == "overlap":
        s["light"] = {"position": [0.5, -1, 8], "ambient": [0.15, 0.15, 0.15], "shadows": True, "radius": 1.2}
        s["objects"].append({"shape": "sphere", "position": [0, 0, 4], "scale": [0.9, 0.9, 0.9]})
        s["objects"].append({"shape": "cube", "position": [0.9, 0.3, 0.8], "scale": [0.9, 0.2, 0.15],
                             "material": {"color": [0.3, 0.5, 0.8]}})
    with open(path, "w") as f:
        json.dump(s, f, indent=1)


def gallery(bin_, out, args, writer):
    size = ["--width", "360", "--height", "240"]
    for name, kind, bad, good, what in GALLERY:
        scene = os.path.join(out, f"gallery_{kind}.json")
        gallery_scene(kind, scene)
        truth = os.path.join(out, f"gallery_{kind}_truth.png")
        if not os.path.exists(truth):
            run([bin_, "render", scene, "--reference", "--samples", str(args.samples), "-o", truth, "--threads", "2"] + size)
        for label, s in (("bad", bad), ("good", good)):
            img = os.path.join(out, f"gallery_{name}_{label}.png")
            run([bin_, "render", scene, "-o", img] + size + sets(s))
            q = psnr(img, truth)
            writer.writerow([name, label, " ".join(f"{k}={v}" for k, v in s) or "defaults", f"{q:.2f}", what])
            print(f"gallery {name} {label}: {q:.2f} dB", flush=True)
        # One image a case: the failure, the defaults (or the fix), the truth.
        parts = [os.path.join(out, f"gallery_{name}_{v}.png") for v in ("bad", "good")] + [truth]
        run(["montage"] + parts + ["-tile", "3x1", "-geometry", "+2+2", os.path.join(out, f"gallery_{name}.png")])
        for part in parts[:2]:
            os.remove(part)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", default=os.path.join(ROOT, "build/app/texview"))
    p.add_argument("--out", default=os.path.join(ROOT, "docs/study/shadows"))
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=360)
    p.add_argument("--samples", type=int, default=4)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--resolutions", type=int, nargs="*", default=[256, 512, 1024, 2048])
    p.add_argument("--biases", type=float, nargs="*", default=[0.5, 1.0, 2.0])
    p.add_argument("--scenes", nargs="*", default=["default", "shapes"])
    p.add_argument("--no-gallery", action="store_true")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    scenes = {"default": (os.path.join(ROOT, "assets/scenes/default.json"), [("light.shadows", "true")]),
              "shapes": (os.path.join(ROOT, "assets/scenes/shapes.json"), [("light.shadows", "true")])}
    with open(os.path.join(args.out, "shadows.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "resolution", "filter", "bias_texels", "frame_ms", "shadow_map_ms", "psnr_db"])
        for name in args.scenes:
            sweep(args.bin, name, scenes[name][0], scenes[name][1], args.out, args, w)
    if not args.no_gallery:
        with open(os.path.join(args.out, "gallery.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["case", "variant", "settings", "psnr_db", "what it shows"])
            gallery(args.bin, args.out, args, w)
    if os.path.exists(os.path.join(args.out, "frame.png")):
        os.remove(os.path.join(args.out, "frame.png"))


if __name__ == "__main__":
    sys.exit(main())
