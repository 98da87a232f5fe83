#!/usr/bin/env python3
"""The peer of `cargo xtask bench`: OpenCV's cv2.stylization on the same image.

Usage: peer.py INPUT.png [OUTPUT.png]. Prints {"median_ms": ..., "runs": [...], "opencv": ...}
on stdout: the median wall time of cv2.stylization (default sigma_s=60, sigma_r=0.45) over 3
runs after one warm-up, image decoding excluded.

Usage: peer.py --once INPUT.png OUTPUT.png: read, stylize and write once and print nothing,
for timing the whole process from outside (as `inkwash stylize` is).

Needs `pip install opencv-python-headless`;
without it, says so on stderr and exits with status 3 (`cargo xtask bench` then reports
"peer skipped: OpenCV is missing").
"""
import json
import sys
import time

try:
    import cv2
except ImportError as e:
    print(f"peer skipped: python3 cannot import cv2 ({e}); pip install opencv-python-headless",
          file=sys.stderr)
    sys.exit(3)


def once(src, dst):
    img = cv2.imread(src, cv2.IMREAD_COLOR)
    if img is None:
        sys.exit(f"cannot read {src}")
    cv2.imwrite(dst, cv2.stylization(img))


def main():
    if sys.argv[1] == "--once":
        once(sys.argv[2], sys.argv[3])
        return
    img = cv2.imread(sys.argv[1], cv2.IMREAD_COLOR)
    if img is None:
        sys.exit(f"cannot read {sys.argv[1]}")
    out = cv2.stylization(img)
    runs = []
    for _ in range(3):
        t = time.perf_counter()
        out = cv2.stylization(img)
        runs.append((time.perf_counter() - t) * 1e3)
    if len(sys.argv) > 2:
        cv2.imwrite(sys.argv[2], out)
    runs.sort()
    print(json.dumps({"median_ms": runs[1], "runs": runs, "opencv": cv2.__version__,
                      "size": [img.shape[1], img.shape[0]]}))


if __name__ == "__main__":
    main()
