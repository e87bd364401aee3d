#!/usr/bin/env python3
"""Writes the soak's stress scene and its camera path (tools/soak.sh, docs/fuzzing.md):
assets/scenes/stress2000.json -- 2000 objects on a 50 x 40 grid, every shape, every texture kind
(none; each library image; each procedural function), every projection, both bump modes,
render.threads 1 -- and tools/soak_path.json, a closed 24 s flight around and over the grid.
Deterministic: run it again and the files do not change."""
import json
import math
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHAPES = ["cube", "sphere", "cylinder", "plane"]
IMAGES = ["bricks.png", "checker.png", "fabric.png", "marble.png", "tiles.png", "uvgrid.png", "wood.png", "world.png"]
FUNCTIONS = ["checker", "stripes", "marble", "wood", "noise", "dots"]
PROJECTIONS = ["uv", "planar", "cylindrical", "spherical"]
COLS, ROWS, STEP = 50, 40, 2.5


def texture(i):
    kind = i % 16  # 1 untextured, 8 images, 6 procedural functions, 1 explicit "none"
    projection = PROJECTIONS[(i // 16) % 4]
    if kind == 0:
        return None
    if kind <= 8:
        return {"type": "image", "image": IMAGES[kind - 1], "projection": projection, "scale": [1 + i % 3, 1]}
    if kind <= 14:
        f = FUNCTIONS[kind - 9]
        t = {"type": "procedural", "function": f, "projection": projection, "frequency": 2 + i % 5,
             "color0": [0.9, 0.85, 0.7], "color1": [0.2, 0.25, 0.4]}
        if f in ("marble", "wood", "noise"):
            t["octaves"] = 1 + i % 6
        if f in ("marble", "wood"):
            t["turbulence"] = 0.5 + (i % 4) * 0.5
        if f == "wood":
            t["rings"] = 4 + i % 8
        if f == "dots":
            t["radius"] = 0.2 + (i % 5) * 0.1
        return t
    return {"type": "none"}


def obj(i):
    col, row = i % COLS, i // COLS
    shape = SHAPES[(i // 3) % 4]
    o = {
        "name": f"{shape} {i}",
        "shape": shape,
        "segments": "auto" if shape in ("sphere", "cylinder") else 2 + i % 3,
        "position": [round((col - (COLS - 1) / 2) * STEP, 3), round((row - (ROWS - 1) / 2) * STEP, 3),
                     0 if shape != "plane" else -0.9],
        "rotation_deg": [0 if shape == "plane" else (i * 37) % 360, 0, (i * 53) % 360],
        "scale": [0.8, 0.8, 0.8] if shape != "plane" else [1.1, 1.1, 1],
        "material": {"color": [0.4 + (i % 7) / 12, 0.4 + (i % 5) / 10, 0.4 + (i % 3) / 6],
                     "ka": 1, "kd": 0.8, "ks": (i % 4) / 4, "shininess": 8 << (i % 5)},
    }
    t = texture(i)
    if t:
        o["texture"] = t
    if i % 11 == 0:
        o["bump"] = {"mode": "noise", "amplitude": 0.05, "frequency": 6}
    elif i % 11 == 5:
        o["bump"] = {"mode": "vertex-random", "amplitude": 0.04, "seed": i}
    return o


def path():
    # A closed loop: around the grid at two heights, then over it; last keyframe = first.
    keys = []
    n = 12
    for k in range(n + 1):
        a = 2 * math.pi * k / n
        r = 55 if k % 2 == 0 else 40
        z = 18 if k % 3 else 30
        keys.append({"time": 2.0 * k, "position": [round(r * math.cos(a), 3), round(r * math.sin(a), 3), z],
                     "target": [round(8 * math.cos(a + 1), 3), round(8 * math.sin(a + 1), 3), 0],
                     "up": [0, 0, 1], "fov_y_deg": 50 + 10 * (k % 3)})
    return {"keyframes": keys}


def main():
    scene = {
        "camera": {"position": [0, -55, 18], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y_deg": 50,
                   "near": 0.5, "far": 200},
        "light": {"position": [20, -30, 40], "color": [1, 1, 1], "intensity": 1, "ambient": [0.2, 0.2, 0.22]},
        "render": {"width": 1280, "height": 900, "shading": "gouraud", "filter": "bilinear", "threads": 1,
                   "background": [0.45, 0.5, 0.6]},
        "objects": [obj(i) for i in range(COLS * ROWS)],
    }
    with open(os.path.join(ROOT, "assets/scenes/stress2000.json"), "w") as f:
        f.write("{\n")
        for key in ("camera", "light", "render"):
            f.write(f'  "{key}": {json.dumps(scene[key])},\n')
        f.write('  "objects": [\n')
        f.write(",\n".join("    " + json.dumps(o) for o in scene["objects"]))
        f.write("\n  ]\n}\n")
    with open(os.path.join(ROOT, "tools/soak_path.json"), "w") as f:
        p = path()
        f.write('{"keyframes": [\n' + ",\n".join("  " + json.dumps(k) for k in p["keyframes"]) + "\n]}\n")


if __name__ == "__main__":
    main()
