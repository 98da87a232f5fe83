#!/usr/bin/env python3
"""Regenerates the README's figures in assets/readme/ from the release binary.

    cargo build --release
    python3 scripts/readme-figures.py [--only NAME ...] [--old-binary PATH]

Needs Python 3 with Pillow (Debian: python3-pil) and, for the shared models,
../shared/models/. Each figure is one or more `inkwash render` calls, composed side by side
with no gap; every call's flags are written out below, so a figure says how it was made.
`--old-binary` names an inkwash built from an earlier commit: the `defaults` figure puts its
defaults (left) beside this build's (right); without it that figure is left as it is.
The bench plots, the viewer screenshot (`cargo test --test viewer -- --ignored
readme_screenshot`) and the glTF export are made elsewhere. Look at every figure after
regenerating it.
"""

import argparse
import os
import subprocess
import sys
import tempfile

from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "assets", "readme")
MODELS = os.path.join(ROOT, "..", "shared", "models")
PRESETS = os.path.join(ROOT, "assets", "presets")

# The still life directed per material: the README's `[material."NAME"]` example.
DIRECTED = """
[material."apple"]
bleeding = 5.0
granulation = 2.5
edge_density = 2.5

[material."ring"]
gaps_overlaps = -2.0
dry_brush = 0.2
wobble = 0.006
"""


def render(binary, tmp, scene, width, height, *flags):
    """One `inkwash render` to a temporary PNG, returned as an RGB image."""
    out = os.path.join(tmp, "frame-%d.png" % len(os.listdir(tmp)))
    cmd = [binary, "render", scene, "--width", str(width), "--height", str(height), "-o", out, *flags]
    subprocess.run(cmd, check=True)
    return Image.open(out).convert("RGB")


def row(images):
    """The images side by side, tops aligned."""
    w = sum(im.width for im in images)
    h = max(im.height for im in images)
    sheet = Image.new("RGB", (w, h))
    x = 0
    for im in images:
        sheet.paste(im, (x, 0))
        x += im.width
    return sheet


def grid(rows):
    """Rows of images stacked, each row as `row`."""
    strips = [row(r) for r in rows]
    sheet = Image.new("RGB", (max(s.width for s in strips), sum(s.height for s in strips)))
    y = 0
    for s in strips:
        sheet.paste(s, (0, y))
        y += s.height
    return sheet


def figures(new, old, tmp):
    """name → a function making that figure."""
    ogre = os.path.join(MODELS, "ogre.obj")
    bunny = os.path.join(MODELS, "stanford-bunny.obj")
    scene = os.path.join(ROOT, "tests", "gltf", "scene.gltf")
    directed = os.path.join(tmp, "still-life.toml")
    with open(directed, "w") as f:
        f.write(DIRECTED)

    def teapots(*variants, size=(560, 400)):
        return row([render(new, tmp, "teapot", *size, *v) for v in variants])

    def ogre_detail(*flags):
        # The ogre at 1280×960, its head and shoulders.
        return render(new, tmp, ogre, 1280, 960, "--style", "ink", *flags).crop((400, 40, 960, 500))

    def preset(name):
        return ["--preset", os.path.join(PRESETS, name + ".toml")]

    def defaults():
        if old is None:
            return None
        pairs = [("teapot", []), (ogre, ["--style", "ink"])]
        return grid([[render(b, tmp, s, 560, 315, *f) for b in (old, new)] for s, f in pairs])

    return {
        "teapot": lambda: render(new, tmp, "teapot", 800, 450),
        "ogre-ink": lambda: render(new, tmp, ogre, 800, 450, "--style", "ink"),
        "defaults": defaults,
        "abstraction": lambda: teapots([], ["--abstraction", "6"]),
        "bleeding": lambda: teapots(["--bleeding", "0"], ["--bleeding", "8"]),
        "gaps-overlaps": lambda: teapots([], ["--gaps-overlaps", "-2"], ["--gaps-overlaps", "2"], size=(480, 400)),
        "ink-diffusion": lambda: row([ogre_detail("--ink-diffusion", "0"), ogre_detail("--ink-diffusion", "6")]),
        "granulation": lambda: teapots(["--granulation", "0"], ["--granulation", "2"]),
        "dry-brush": lambda: teapots([], ["--dry-brush", "0.35"]),
        "flying-white": lambda: teapots(["--style", "ink"], ["--style", "ink", "--dry-brush", "0.35"]),
        "paper-color": lambda: teapots(["--paper-color", "1,1,1"], []),
        "materials": lambda: row(
            [render(new, tmp, "still-life", 484, 360), render(new, tmp, "still-life", 484, 360, "--preset", directed)]
        ),
        "gltf": lambda: row(
            [render(new, tmp, scene, 404, 300), render(new, tmp, scene, 404, 300, "--camera", "view")]
        ),
        "presets": lambda: grid(
            [
                [render(new, tmp, "teapot", 420, 300, *preset("wet-in-wet")), render(new, tmp, ogre, 420, 300, *preset("xuan-ink"))],
                [render(new, tmp, bunny, 420, 300, *preset("wet-in-wet")), render(new, tmp, "teapot", 420, 300, *preset("xuan-ink"))],
            ]
        ),
    }


def turntables(new, tmp):
    """The two turntable GIFs of the object-space pigment section."""
    for space in ("screen", "object"):
        gif = os.path.join(OUT, "turntable-%s.gif" % space)
        frames = os.path.join(tmp, space + "-%04d.png")
        cmd = [new, "render", "teapot", "--turntable", "36", "--width", "256", "--height", "256",
               "--pigment-space", space, "-o", frames, "--gif", gif]
        subprocess.run(cmd, check=True)
        print(gif)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "inkwash"))
    ap.add_argument("--old-binary", help="an inkwash from an earlier commit, for the defaults figure")
    ap.add_argument("--only", nargs="*", help="figure names (default: all, and the turntables)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        table = figures(args.binary, args.old_binary, tmp)
        names = args.only or list(table) + ["turntables"]
        for name in names:
            if name == "turntables":
                turntables(args.binary, tmp)
                continue
            if name not in table:
                sys.exit("error: no figure named %r (one of: %s)" % (name, ", ".join(table)))
            image = table[name]()
            if image is None:
                print("%s: skipped (needs --old-binary)" % name)
                continue
            path = os.path.join(OUT, name + ".png")
            image.save(path, optimize=True)
            print(path, "%d×%d" % image.size)


if __name__ == "__main__":
    main()
