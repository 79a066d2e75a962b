#!/usr/bin/python3
"""Trains swarmfuse's drone detector and exports it to ONNX for OpenCV DNN.

A small single-stage CNN with a YOLO-style grid head (stride 16, one box per
cell: objectness, centre offset in the cell, log width and height) learns from
the folders `swarmfuse render` writes (drone_<id>/images.csv, boxes.csv,
color/*.png). One documented command (frontend/training/README.md):

  nice -n 10 /usr/bin/python3 frontend/training/train_detector.py \
      --data build/train_data --out frontend/model/drone_detector.onnx

Deterministic for a given data set and seed: fixed seeds, 2 threads.
"""
import argparse
import csv
import glob
import json
import os
import random
import time

import numpy as np
import onnx
import torch
import torch.nn as nn
from PIL import Image

STRIDE = 16
# A box is a positive when the drone is mostly visible and wide enough to see;
# fainter drones are "ignore" (neither positive nor negative).
MIN_POS_WIDTH = 6.0
MIN_POS_VISIBLE = 0.5
MIN_IGNORE_VISIBLE = 0.05


def load_folder(folder):
    """Images (uint8 HxWx3, BGR like cv::imread) and their boxes."""
    boxes = {}
    with open(os.path.join(folder, "boxes.csv")) as f:
        for r in csv.DictReader(f):
            boxes.setdefault(r["color"], []).append(r)
    images, labels = [], []
    with open(os.path.join(folder, "images.csv")) as f:
        for r in csv.DictReader(f):
            img = np.asarray(Image.open(os.path.join(folder, r["color"])).convert("RGB"))
            images.append(img[:, :, ::-1].copy())
            pos, ign = [], []
            for b in boxes.get(r["color"], []):
                x, y, w, h = (float(b[k]) for k in ("x", "y", "w", "h"))
                vis = float(b["visible_fraction"])
                clipped = w * h / max(1e-9, float(b["unclipped_area_px"]))
                if vis >= MIN_POS_VISIBLE and w >= MIN_POS_WIDTH and clipped >= 0.5:
                    pos.append((x, y, w, h))
                elif vis >= MIN_IGNORE_VISIBLE and w > 0 and h > 0:
                    ign.append((x, y, w, h))
            labels.append((pos, ign))
    return images, labels


def encode(labels, gh, gw):
    """Per-cell targets: obj (1/0), weight (0 = ignore), box (4)."""
    n = len(labels)
    obj = np.zeros((n, gh, gw), np.float32)
    wgt = np.ones((n, gh, gw), np.float32)
    box = np.zeros((n, 4, gh, gw), np.float32)
    for i, (pos, ign) in enumerate(labels):
        for (x, y, w, h) in ign:
            c0, c1 = int(x // STRIDE), int((x + w) // STRIDE)
            r0, r1 = int(y // STRIDE), int((y + h) // STRIDE)
            wgt[i, max(0, r0):min(gh, r1 + 1), max(0, c0):min(gw, c1 + 1)] = 0.0
        for (x, y, w, h) in pos:
            cx, cy = x + 0.5 * w, y + 0.5 * h
            c, r = min(gw - 1, int(cx // STRIDE)), min(gh - 1, int(cy // STRIDE))
            # Cells next to a big drone's centre see it too: not negatives.
            if w > 2 * STRIDE:
                wgt[i, max(0, r - 1):r + 2, max(0, c - 1):c + 2] = 0.0
            obj[i, r, c] = 1.0
            wgt[i, r, c] = 1.0
            box[i, :, r, c] = (cx / STRIDE - c, cy / STRIDE - r,
                               np.log(w / STRIDE), np.log(h / STRIDE))
    return obj, wgt, box


def conv(cin, cout, stride=1, dilation=1):
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class DroneNet(nn.Module):
    """Input 1x3xHxW BGR in 0..255; output 1x5x(H/16)x(W/16), raw (logits)."""

    def __init__(self):
        super().__init__()
        self.body = nn.Sequential(
            conv(3, 16, 2), conv(16, 32, 2), conv(32, 32), conv(32, 64, 2), conv(64, 64),
            conv(64, 96, 2), conv(96, 96), conv(96, 96, dilation=2))
        self.head = nn.Conv2d(96, 5, 1)

    def forward(self, x):
        return self.head(self.body(x * (1.0 / 255.0) - 0.5))


def loss_fn(out, obj, wgt, box):
    logit = out[:, 0]
    bce = nn.functional.binary_cross_entropy_with_logits(logit, obj, reduction="none")
    p = torch.sigmoid(logit)
    focal = bce * ((obj - p).abs() ** 2)  # focal loss, gamma = 2
    npos = obj.sum().clamp(min=1.0)
    l_obj = (focal * wgt).sum() / npos
    m = obj.unsqueeze(1)
    pred = torch.cat([torch.sigmoid(out[:, 1:3]), out[:, 3:5]], 1)
    l_box = (nn.functional.smooth_l1_loss(pred, box, reduction="none", beta=0.1) * m).sum() / npos
    return l_obj + 2.0 * l_box


def export_onnx(model, h, w, path):
    model.eval()
    x = torch.zeros(1, 3, h, w)
    tmp = path + ".tmp.onnx"
    torch.onnx.export(model, x, tmp, opset_version=12, input_names=["image"],
                      output_names=["grid"])
    m = onnx.load(tmp)
    # OpenCV 4.6 refuses Identity nodes on initializers (toolchain notes):
    # replace each by a copy of the initializer under the output's name.
    inits = {i.name: i for i in m.graph.initializer}
    keep = []
    for node in m.graph.node:
        if node.op_type == "Identity" and node.input[0] in inits:
            t = onnx.TensorProto()
            t.CopyFrom(inits[node.input[0]])
            t.name = node.output[0]
            m.graph.initializer.append(t)
        else:
            keep.append(node)
    del m.graph.node[:]
    m.graph.node.extend(keep)
    onnx.checker.check_model(m)
    onnx.save(m, path)
    os.remove(tmp)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, help="directory of `swarmfuse render` outputs")
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--max-minutes", type=float, default=60.0,
                    help="stop early (at an epoch end) to keep training under this")
    a = ap.parse_args()
    torch.set_num_threads(2)
    random.seed(a.seed)
    np.random.seed(a.seed)
    torch.manual_seed(a.seed)
    start = time.time()
    folders = sorted(os.path.dirname(p) for p in
                     glob.glob(os.path.join(a.data, "**", "boxes.csv"), recursive=True))
    images, labels = [], []
    for f in folders:
        i, l = load_folder(f)
        images += i
        labels += l
    if not images:
        raise SystemExit(f"{a.data}: no drone_*/boxes.csv folders (run `swarmfuse render`)")
    h, w = images[0].shape[:2]
    gh, gw = h // STRIDE, w // STRIDE
    x = torch.from_numpy(np.stack(images)).permute(0, 3, 1, 2).contiguous()  # uint8
    obj, wgt, box = (torch.from_numpy(t) for t in encode(labels, gh, gw))
    # The horizontally mirrored targets, for flip augmentation.
    labels_f = [([(w - bx - bw, by, bw, bh) for (bx, by, bw, bh) in p],
                 [(w - bx - bw, by, bw, bh) for (bx, by, bw, bh) in g]) for p, g in labels]
    obj_f, wgt_f, box_f = (torch.from_numpy(t) for t in encode(labels_f, gh, gw))
    npos = int(obj.sum())
    print(f"{len(images)} images {w}x{h} from {len(folders)} folders, {npos} positives, "
          f"loaded in {time.time() - start:.0f} s", flush=True)
    model = DroneNet()
    opt = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=1e-4)
    steps = a.epochs * ((len(images) + a.batch - 1) // a.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=steps,
                                                pct_start=0.15)
    g = torch.Generator().manual_seed(a.seed)
    epochs_done = 0
    for epoch in range(a.epochs):
        model.train()
        perm = torch.randperm(len(images), generator=g)
        total = 0.0
        for k in range(0, len(images), a.batch):
            idx = perm[k:k + a.batch]
            flip = torch.rand(len(idx), generator=g) < 0.5
            xb = x[idx].float()
            xb[flip] = xb[flip].flip(3)
            ob = torch.where(flip[:, None, None], obj_f[idx], obj[idx])
            wb = torch.where(flip[:, None, None], wgt_f[idx], wgt[idx])
            bb = torch.where(flip[:, None, None, None], box_f[idx], box[idx])
            # Brightness and contrast jitter beyond the renderer's own.
            gain = 0.8 + 0.4 * torch.rand(len(idx), 1, 1, 1, generator=g)
            xb = (xb * gain).clamp(0, 255)
            loss = loss_fn(model(xb), ob, wb, bb)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss) * len(idx)
        epochs_done = epoch + 1
        minutes = (time.time() - start) / 60
        print(f"epoch {epoch + 1}/{a.epochs} loss {total / len(images):.4f} "
              f"({minutes:.1f} min)", flush=True)
        if minutes * (epoch + 2) / (epoch + 1) > a.max_minutes:
            print("stopping: the next epoch would pass --max-minutes", flush=True)
            break
    export_onnx(model, h, w, a.out)
    params = sum(p.numel() for p in model.parameters())
    info = {"images": len(images), "positives": npos, "folders": len(folders),
            "epochs": epochs_done, "parameters": params, "seed": a.seed,
            "train_minutes": round((time.time() - start) / 60, 2),
            "input": [3, h, w], "stride": STRIDE, "onnx_bytes": os.path.getsize(a.out)}
    with open(os.path.splitext(a.out)[0] + ".train.json", "w") as f:
        json.dump(info, f, indent=1, sort_keys=True)
    print(json.dumps(info), flush=True)


if __name__ == "__main__":
    main()
