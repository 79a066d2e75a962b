#!/usr/bin/python3
"""Draws one rendered image with its true boxes (green) and the frontend's
detections (red, from `swarmfuse detect`'s detections.csv) for docs/frontend.md.

  /usr/bin/python3 frontend/training/draw_boxes.py --folder DIR/drone_0 \
      --detections det.csv --image color/000420.png --t 21.0 --out docs/images/frontend_boxes.png
"""
import argparse
import csv
import os

from PIL import Image, ImageDraw


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--folder", required=True)
    ap.add_argument("--detections", required=True)
    ap.add_argument("--image", required=True, help="colour image, relative to --folder")
    ap.add_argument("--t", type=float, required=True, help="its time in images.csv")
    ap.add_argument("--out", required=True)
    ap.add_argument("--scale", type=int, default=2)
    a = ap.parse_args()
    s = a.scale
    img = Image.open(os.path.join(a.folder, a.image)).convert("RGB")
    img = img.resize((img.width * s, img.height * s), Image.NEAREST)
    d = ImageDraw.Draw(img)
    with open(os.path.join(a.folder, "boxes.csv")) as f:
        for r in csv.DictReader(f):
            if r["color"] == a.image and float(r["visible_fraction"]) > 0.3:
                x, y, w, h = (float(r[k]) * s for k in "xywh")
                d.rectangle([x, y, x + w, y + h], outline=(0, 255, 0), width=1)
                d.text((x, y + h + 2), f"{float(r['distance_m']):.1f} m", fill=(0, 255, 0))
    with open(a.detections) as f:
        for r in csv.DictReader(f):
            if abs(float(r["t"]) - a.t) < 1e-6:
                x, y, w, h = (float(r[k]) * s for k in "uvwh")
                d.rectangle([x - 2, y - 2, x + w + 2, y + h + 2], outline=(255, 40, 40), width=1)
                d.text((x, y - 12), f"#{r['track']} {r['source'][0]}", fill=(255, 40, 40))
    img.save(a.out, optimize=True)


if __name__ == "__main__":
    main()
