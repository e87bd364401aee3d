#!/usr/bin/env python3
"""The surface-detail study (issue 26 item 5; docs/study.md section 7): none, bump, normal map,
parallax and displacement at several render.lod_tolerance_px, on the scenes of
assets/scenes/study/detail/, each against the ground truth `texview render --reference --samples N`,
which casts the height field's displaced surface whatever the method (docs/scene-format.md, "The
truth of each map"). Then the gallery of the methods' failure cases.

    python3 tools/detail_study.py [--bin build/app/texview] [--out docs/study/detail]
                                  [--samples 8] [--frames 5] [--quick] [--scenes NAME ...] [--size W H]
                                  [--no-gallery] [--gallery-only] [--normal-shading-only]

Accuracy is PSNR over all pixels (ImageMagick's `compare -metric PSNR`) of `texview render`
against the truth: it does not depend on the machine's load. Time is `texview bench`'s median_ms
(2 threads, after 3 unmeasured frames, so a displaced surface's cut is made before the timing and
a still camera keeps it): wall clock, so on a busy machine only the ordering means much; the CSV
says `busy` when the load average at the start passed 1.5.

Each scene holds one object with a `height_map` in mode displace whose scale is the one the
library normal map (X_normal.png, strength STRENGTH) stands for; the methods rewrite that
object's maps:
    none            no map
    bump            height_map mode bump
    normal          normal_map X_normal.png at strength STRENGTH, no height map
    parallax        height_map mode parallax (the step count is the rule's own, 2 to 64 a pixel
                    by the view angle and the footprint: not a setting)
    displace-T      height_map mode displace at render.lod_tolerance_px T
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STRENGTH = 2.0
# The gallery's crops of the 480 x 270 frames (w, h, x, y).
CROPS = {"normal-flat-silhouette": (130, 90, 270, 50), "normal-no-occlusion": (160, 60, 160, 90),
         "parallax-grazing": (120, 50, 300, 95), "parallax-swimming": (160, 120, 160, 70),
         "parallax-edge": (160, 90, 100, 25), "displace-popping": (160, 160, 160, 55)}
TOLERANCES = [32.0, 8.0, 2.0, 0.5]  # at 4 px and under, the cuts of these scenes' views reach
# the largest count (256 segments a patch edge) where they are near: finer asks for nothing more


def run(args):
    return subprocess.run(args, check=True, capture_output=True, text=True)


def psnr(a, b, crop=None):
    if crop:
        w, h, x, y = crop
        args = ["compare", "-metric", "PSNR", a + f"[{w}x{h}+{x}+{y}]", b + f"[{w}x{h}+{x}+{y}]", "null:"]
    else:
        args = ["compare", "-metric", "PSNR", a, b, "null:"]
    r = subprocess.run(args, capture_output=True, text=True)
    text = (r.stderr or r.stdout).strip().split()[0]
    return 99.0 if text == "inf" else min(99.0, float(text))


def methods(quick):
    out = [("none", None), ("bump", "bump"), ("normal", "normal"), ("parallax", "parallax")]
    tols = [2.0, 0.5] if quick else TOLERANCES
    return out + [(f"displace-{t:g}", ("displace", t)) for t in tols]


def variant(scene, how):
    """The scene with its mapped object's maps rewritten for one method."""
    s = json.loads(json.dumps(scene))
    for o in s["objects"]:
        hm = o.get("height_map")
        if not hm:
            continue
        if how is None:
            del o["height_map"]
        elif how == "normal":
            o["normal_map"] = {"image": hm["image"].replace("_height.png", "_normal.png"), "strength": STRENGTH}
            del o["height_map"]
        elif how in ("bump", "parallax"):
            hm["mode"] = how
        else:
            hm["mode"] = "displace"
            s.setdefault("render", {})["lod_tolerance_px"] = how[1]
    return s


class Study:
    def __init__(self, a):
        self.a = a
        self.tmp = tempfile.mkdtemp(prefix="detail_study_")
        os.makedirs(a.out, exist_ok=True)

    def write(self, scene, name):
        path = os.path.join(self.tmp, name + ".json")
        with open(path, "w") as f:
            json.dump(scene, f)
        return path

    def size(self):
        return ["--width", str(self.a.size[0]), "--height", str(self.a.size[1])] if self.a.size else []

    def render(self, path, out, extra=()):
        run([self.a.bin, "render", path, "-o", out, "--threads", "2", *self.size(), *extra])

    def truth(self, path, out, extra=()):
        self.render(path, out, ["--reference", "--samples", str(self.a.samples), *extra])

    def bench(self, path, extra=()):
        r = run([self.a.bin, "bench", path, "--frames", str(self.a.frames), "--threads", "2", *self.size(), *extra])
        return json.loads(r.stdout.strip().splitlines()[-1])


def busy():
    try:
        return os.getloadavg()[0] > 1.5
    except OSError:
        return True


def sweep(st, names):
    a = st.a
    rows = []
    for name in names:
        scene = json.load(open(os.path.join(ROOT, "assets/scenes/study/detail", name + ".json")))
        base = st.write(scene, name)
        truth = os.path.join(a.out, f"{name}_truth.png")
        if a.reuse_truth and os.path.isfile(truth) and os.path.getmtime(truth) > os.path.getmtime(
                os.path.join(ROOT, "assets/scenes/study/detail", name + ".json")):
            print(f"{name}: truth kept from the last run ({truth})", file=sys.stderr, flush=True)
        else:
            print(f"{name}: truth at {a.samples}x{a.samples} rays a pixel", file=sys.stderr, flush=True)
            st.truth(base, truth)
        for label, how in methods(a.quick):
            path = st.write(variant(scene, how), f"{name}_{label}")
            img = os.path.join(a.out, f"{name}_{label}.png")
            st.render(path, img)
            load = busy()
            b = st.bench(path)
            rows.append({"scene": name, "method": label, "frame_ms": b["median_ms"],
                         "psnr": round(psnr(img, truth), 2), "triangles": b["triangles_drawn"],
                         "pixels_shaded": b["pixels_shaded"], "busy": int(load)})
            print(f"  {label:14s} {b['median_ms']:8.2f} ms  {rows[-1]['psnr']:6.2f} dB"
                  f"{'  (busy)' if load else ''}", file=sys.stderr, flush=True)
            if label not in ("none", "normal", "parallax", "displace-0.5"):
                os.remove(img)  # the images the gallery and the docs show are kept
    return rows


def normal_shading(st, names):
    """The normal map against the truth of its own shading: the same map copied out of the
    library, so that no height field is known for it and the truth shades the flat object with
    the map, exactly filtered (docs/scene-format.md, "The truth of each map"). What is left is the
    rasterizer's sampling error; the sweep's figure against the displaced surface adds what the
    map does not model."""
    a = st.a
    rows = []
    for name in names:
        scene = json.load(open(os.path.join(ROOT, "assets/scenes/study/detail", name + ".json")))
        s = variant(scene, "normal")
        for o in s["objects"]:
            if "normal_map" in o:
                src = os.path.join(ROOT, "assets/textures", o["normal_map"]["image"])
                copy = os.path.join(st.tmp, "unpaired_" + os.path.basename(src))
                shutil.copyfile(src, copy)
                o["normal_map"]["image"] = copy
        path = st.write(s, f"{name}_normal_unpaired")
        img = os.path.join(a.out, f"{name}_normal.png")
        if not os.path.isfile(img):
            st.render(st.write(variant(scene, "normal"), f"{name}_normal"), img)
        truth = os.path.join(st.tmp, f"{name}_normal_shading_truth.png")
        print(f"{name}: the normal map's shading truth at {a.samples}x{a.samples}", file=sys.stderr, flush=True)
        st.truth(path, truth)
        ref = os.path.join(st.tmp, f"{name}_normal_ref1.png")
        st.render(path, ref, ["--reference"])
        rows.append({"scene": name, "psnr_shading_truth": round(psnr(img, truth), 2),
                     "psnr_one_ray_reference": round(psnr(img, ref), 2),
                     "psnr_surface_truth": round(psnr(img, os.path.join(a.out, f"{name}_truth.png")), 2)})
        print(f"  {rows[-1]}", file=sys.stderr, flush=True)
    with open(os.path.join(a.out, "normal_shading.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def pareto(rows):
    front, best = set(), -1.0
    for r in sorted(rows, key=lambda r: (r["frame_ms"], -r["psnr"])):
        if r["psnr"] > best:
            front.add(r["method"])
            best = r["psnr"]
    return front


def charts(st, rows):
    a = st.a
    for name in sorted({r["scene"] for r in rows}):
        rs = [r for r in rows if r["scene"] == name]
        front = pareto(rs)
        dat = lambda part: os.path.join(a.out, f"pareto_{name}_{part}.dat")
        with open(dat("all"), "w") as f:
            # Methods that draw the same frame (the floor's and the wall's 2 and 0.5 px cuts) land
            # on one spot: one label names them all, the other points go unlabelled.
            same = lambda r, o: r["psnr"] == o["psnr"] and r["triangles"] == o["triangles"]
            for k, r in enumerate(rs):
                if any(same(r, o) for o in rs[:k]):
                    label = ""
                else:
                    label = ", ".join(o["method"] for o in rs if same(r, o))
                f.write(f'{r["frame_ms"]:.3f} {r["psnr"]:.2f} "{label}"\n')
        with open(dat("front"), "w") as f:
            for r in sorted((r for r in rs if r["method"] in front), key=lambda r: r["frame_ms"]):
                f.write(f'{r["frame_ms"]:.3f} {r["psnr"]:.2f} "{r["method"]}"\n')
        q = lambda p: "'" + p.replace("'", "''") + "'"
        busy_note = " (busy machine: ordering only)" if any(r["busy"] for r in rs) else ""
        script = (f"set terminal pngcairo size 1000,640 font ',10'\nset output {q(os.path.join(a.out, f'pareto_{name}.png'))}\n"
                  f"set title {q(f'{name}: PSNR against the truth ({a.samples}x{a.samples} rays a pixel) against time')}\n"
                  f"set xlabel {q('median ms per frame, 480x270, 2 threads (log)' + busy_note)}\n"
                  "set ylabel 'PSNR against the ground truth, all pixels (dB)'\n"
                  "set logscale x\nset grid\nset key bottom right\nset offsets graph 0.05, graph 0.15, graph 0.05, graph 0.05\n"
                  f"plot {q(dat('all'))} using 1:2 with points pt 7 ps 1.2 lc rgb '#1f5fbf' title 'method', \\\n"
                  f"     {q(dat('all'))} using 1:2:3 with labels left offset 0.8,-0.4 font ',8' tc rgb '#203060' notitle, \\\n"
                  f"     {q(dat('front'))} using 1:2 with linespoints pt 7 ps 0.8 lw 2 lc rgb '#d62728' title 'Pareto front'\n")
        p = subprocess.run(["gnuplot"], input=script, text=True, capture_output=True)
        if p.returncode != 0:
            print(p.stderr, file=sys.stderr)
        for part in ("all", "front"):
            os.remove(dat(part))


def write_table(st, rows):
    a = st.a
    with open(os.path.join(a.out, "detail.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["scene", "method", "frame_ms", "psnr", "triangles", "pixels_shaded", "busy", "pareto"], lineterminator="\n")
        w.writeheader()
        fronts = {n: pareto([r for r in rows if r["scene"] == n]) for n in {r["scene"] for r in rows}}
        for r in rows:
            w.writerow(dict(r, pareto=int(r["method"] in fronts[r["scene"]])))


# ---- The gallery ------------------------------------------------------------------------------

def label_image(img, text, out):
    run(["convert", img, "-background", "white", "-fill", "black", "-font", "DejaVu-Sans", "-pointsize", "13",
         f"label:{text}", "-gravity", "center", "-append", out])


def zoom(img, crop, out, factor=2):
    w, h, x, y = crop
    run(["convert", img, "-crop", f"{w}x{h}+{x}+{y}", "+repage", "-filter", "point", "-resize", f"{factor * 100}%", out])


def strip(parts, out):
    """Images with their captions side by side: parts = [(png, caption)]."""
    labelled = []
    for k, (png, caption) in enumerate(parts):
        p = out + f".part{k}.png"
        label_image(png, caption, p)
        labelled.append(p)
    run(["convert", *labelled, "-background", "white", "-splice", "6x0", "+append", out])
    for p in labelled:
        os.remove(p)


def gallery(st):
    a = st.a
    g = os.path.join(a.out, "gallery")
    os.makedirs(g, exist_ok=True)
    cases = []
    scenes = {n: json.load(open(os.path.join(ROOT, "assets/scenes/study/detail", n + ".json")))
              for n in ("grazing-tiles", "silhouette-cube", "displaced-sphere")}

    def frame(name, how, tag, extra=()):
        kept = os.path.join(a.out, f"{name}_{tag}.png")  # the sweep's image of the same method
        if not extra and os.path.isfile(kept):
            return kept
        path = st.write(variant(scenes[name], how), f"g_{name}_{tag}")
        img = os.path.join(st.tmp, f"g_{name}_{tag}.png")
        st.render(path, img, extra)
        return img

    def truth_of(name, extra=(), tag="0"):
        kept = os.path.join(a.out, f"{name}_truth.png")
        if not extra and os.path.isfile(kept):
            return kept
        path = st.write(scenes[name], f"g_{name}_truth_{tag}")
        img = os.path.join(st.tmp, f"g_{name}_truth_{tag}.png")
        st.truth(path, img, extra)
        return img

    def compare_case(case, what, name, crop, factor, shown):
        """Crops of the methods `shown` ([(label, how)]) and of the truth, enlarged, each with
        its PSNR over the frame and over the crop."""
        t = truth_of(name)
        parts, nums = [], []
        for label, how in shown + [("truth", None)]:
            img = t if label == "truth" else frame(name, how, label)
            z = os.path.join(st.tmp, f"{case}_{label}.zoom.png")
            zoom(img, crop, z, factor)
            if label == "truth":
                parts.append((z, "truth"))
                continue
            whole, here = psnr(img, t), psnr(img, t, crop)
            parts.append((z, f"{label}: {whole:.1f} dB frame, {here:.1f} dB here"))
            nums.append(f"{label} {whole:.1f} / {here:.1f} dB")
        out = os.path.join(g, case + ".png")
        strip(parts, out)
        cases.append({"case": case, "image": os.path.relpath(out, a.out), "what": what, "numbers": "; ".join(nums)})

    # 1. Normal maps: a flat silhouette and no occlusion, against displacement (0.5 px) and the truth.
    both = [("normal", "normal"), ("displace-0.5", ("displace", 0.5))]
    compare_case("normal-flat-silhouette", "the sphere's outline", "displaced-sphere", CROPS["normal-flat-silhouette"], 3, both)
    compare_case("normal-no-occlusion", "the grazing floor: grout behind tiles", "grazing-tiles", CROPS["normal-no-occlusion"], 3, both)
    # 2. Parallax at a grazing angle, against displacement and the truth. (No stair steps show at
    # the rule's step counts with its secant refinement; the step count is not a setting.)
    compare_case("parallax-grazing", "the far floor, grazing", "grazing-tiles", CROPS["parallax-grazing"], 3,
                 [("parallax", "parallax"), ("displace-0.5", ("displace", 0.5))])
    # 3. Parallax at the texture's edge: the cube's edges, where the marched field runs off the face.
    compare_case("parallax-edge", "the cube's edges", "silhouette-cube", CROPS["parallax-edge"], 3,
                 [("parallax", "parallax"), ("displace-0.5", ("displace", 0.5))])

    # 4. Parallax swimming: two frames of a camera moving sideways, each against its own truth.
    cam = scenes["grazing-tiles"]["camera"]
    parts, nums = [], []
    for k, dx in enumerate((0.0, 0.25)):
        pos = [cam["position"][0] + dx, cam["position"][1], cam["position"][2]]
        extra = ["--set", f"camera.position={json.dumps(pos)}", "--set",
                 f"camera.target={json.dumps([cam['target'][0] + dx, cam['target'][1], cam['target'][2]])}"]
        t = truth_of("grazing-tiles", extra, f"swim{k}")
        px = frame("grazing-tiles", "parallax", f"swim{k}", extra)
        crop = CROPS["parallax-swimming"]
        for img, cap in ((px, f"parallax, frame {k + 1}"), (t, f"truth, frame {k + 1}")):
            z = img + ".zoomswim.png"
            zoom(img, crop, z, 2)
            parts.append((z, cap if cap.startswith("truth") else f"{cap}: {psnr(img, t, crop):.1f} dB here"))
        nums.append(f"frame {k + 1} {psnr(px, t):.1f} / {psnr(px, t, crop):.1f} dB")
    out = os.path.join(g, "parallax-swimming.png")
    strip(parts, out)
    cases.append({"case": "parallax-swimming", "image": os.path.relpath(out, a.out),
                  "what": "camera 0.25 sideways between the frames", "numbers": "; ".join(nums)})

    # 5. Displacement popping: the camera dollies in (0.1 % a frame) until the cut's triangle
    # count changes, at a coarse tolerance (8 px) and at the default (0.5 px): the two frames
    # across the change, the pixels that changed by more than 8/255 between them, and the same
    # count between the truth's two frames (4 x 4 rays a pixel), which is the motion's own change:
    # what the cut adds over it is the pop.
    sph = scenes["displaced-sphere"]
    c0 = sph["camera"]["position"]
    fuzz = f"{8 / 255 * 100:.3f}%"

    def changed(x, y):
        r = subprocess.run(["compare", "-metric", "AE", "-fuzz", fuzz, x, y, "null:"], capture_output=True, text=True)
        return int(float((r.stderr.split() or ["0"])[0]))

    def heat(x, y, out):
        subprocess.run(["compare", x, y, "-compose", "src", "-highlight-color", "red", "-lowlight-color", "black",
                        "-fuzz", fuzz, out], capture_output=True)

    parts, nums = [], []
    for tol in (8.0, 0.5):
        path = st.write(variant(sph, ("displace", tol)), f"g_pop_{tol:g}")
        prev, found = None, None
        for k in range(0, 25):
            f = 1 - 0.001 * k
            pos = [c0[0] * f, c0[1] * f, c0[2] * f]
            img = os.path.join(st.tmp, f"g_pop_{tol:g}_{k}.png")
            r = run([a.bin, "render", path, "-o", img, "--threads", "2", "--set", f"camera.position={json.dumps(pos)}"])
            tris = int(r.stdout.split(" triangles drawn")[0].split()[-1]) if "triangles drawn" in r.stdout else -1
            if prev and tris != prev[1]:
                found = (prev, (img, tris, pos))
                break
            prev = (img, tris, pos)
        if not found:
            nums.append(f"{tol:g} px: no level change in 25 frames")
            continue
        (ia, ta, pa), (ib, tb, pb) = found
        truths = []
        for k, pos in enumerate((pa, pb)):
            t = os.path.join(st.tmp, f"g_pop_{tol:g}_truth{k}.png")
            st.render(st.write(sph, f"g_pop_truth_{tol:g}_{k}"), t,
                      ["--reference", "--samples", "4", "--set", f"camera.position={json.dumps(pos)}"])
            truths.append(t)
        d, dt = os.path.join(st.tmp, f"g_pop_{tol:g}_diff.png"), os.path.join(st.tmp, f"g_pop_{tol:g}_tdiff.png")
        heat(ia, ib, d)
        heat(truths[0], truths[1], dt)
        n, nt = changed(ia, ib), changed(truths[0], truths[1])
        crop = CROPS["displace-popping"]
        zs = []
        for img in (ia, ib, d, dt):
            zs.append(img + f".z{len(zs)}.png")
            zoom(img, crop, zs[-1], 2)
        pa_db, pb_db = psnr(ia, truths[0]), psnr(ib, truths[1])
        parts += [(zs[0], f"{tol:g} px: {ta} triangles, {pa_db:.1f} dB"), (zs[1], f"next frame: {tb} triangles, {pb_db:.1f} dB"),
                  (zs[2], f"changed > 8/255: {n} pixels"), (zs[3], f"the truth's own change: {nt}")]
        nums.append(f"{tol:g} px: {ta} -> {tb} triangles, {pa_db:.1f} -> {pb_db:.1f} dB, {n} pixels changed > 8/255 "
                    f"against the truth's {nt}")
    out = os.path.join(g, "displace-popping.png")
    if parts:
        strip(parts, out)
    cases.append({"case": "displace-popping", "image": os.path.relpath(out, a.out),
                  "what": "the camera dollying in 0.1 % a frame until the cut changes", "numbers": "; ".join(nums)})

    with open(os.path.join(g, "gallery.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["case", "image", "what", "numbers"], lineterminator="\n")
        w.writeheader()
        w.writerows(cases)
    for c in cases:
        print(f"{c['case']}: {c['numbers']}", file=sys.stderr)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bin", default=os.path.join(ROOT, "build/app/texview"))
    p.add_argument("--out", default=os.path.join(ROOT, "docs/study/detail"))
    p.add_argument("--samples", type=int, default=8, help="truth rays a pixel per axis")
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="two tolerances, for the smoke test")
    p.add_argument("--scenes", nargs="*", default=["grazing-tiles", "closeup-bricks", "silhouette-cube", "displaced-sphere"])
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="the sweep's frame size (default: the scenes' 480x270)")
    p.add_argument("--reuse-truth", action="store_true", help="keep a scene's truth image from a run with the same samples")
    p.add_argument("--no-gallery", action="store_true")
    p.add_argument("--gallery-only", action="store_true")
    p.add_argument("--normal-shading-only", action="store_true", help="only the normal map against its own shading's truth")
    a = p.parse_args()
    for n in a.scenes:
        if not os.path.isfile(os.path.join(ROOT, "assets/scenes/study/detail", n + ".json")):
            p.error(f"--scenes {n}: no assets/scenes/study/detail/{n}.json")
    st = Study(a)
    try:
        if a.normal_shading_only:
            normal_shading(st, a.scenes)
            return
        if not a.gallery_only:
            rows = sweep(st, a.scenes)
            write_table(st, rows)
            charts(st, rows)
            if not a.quick:
                normal_shading(st, a.scenes)
        if not a.no_gallery:
            gallery(st)
    finally:
        shutil.rmtree(st.tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
