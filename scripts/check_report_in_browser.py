#!/usr/bin/env python3
"""Opens a report.html in headless Chromium as a reader would and checks what it shows.

Usage: scripts/check_report_in_browser.py DIR [--png OUT.png]

1. Screenshot at 1280 px width (Chromium's --screenshot); the image must not be blank: at least
   2 % of its pixels differ from white.
2. Layout: a copy of the page with a small inline script appended (the report itself has none)
   is loaded with --dump-dom; the script records each figure's rendered width and height. Every
   figure must be shown at the page's content width (900-1100 px at a 1280 px window) with the
   aspect ratio of its SVG (within 2 %), and there must be as many figures as SVG files.
Exit 0 when every check passes, 1 otherwise (the reason on stderr). Needs only python3 and
chromium (Debian package `chromium`).
"""
import glob
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    sys.exit("chromium not found: install the Debian package `chromium`")


def run(args, timeout=120):
    base = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            "--disable-dev-shm-usage", "--no-first-run", "--no-default-browser-check"]
    return subprocess.run(base + args, capture_output=True, text=True, timeout=timeout)


def png_pixels(path):
    """Width, height and rows of RGB(A) bytes of a PNG (8-bit, colour types 2 and 6)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n = struct.unpack(">I", data[pos:pos + 4])[0]
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), f"unsupported PNG depth {depth} type {ctype}"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    out_png = sys.argv[sys.argv.index("--png") + 1] if "--png" in sys.argv else None
    page = os.path.join(d, "report.html")
    if not os.path.isfile(page):
        sys.exit(f"{page}: missing (run `ocrtol report {d}` first)")
    svgs = sorted(glob.glob(os.path.join(d, "*.svg")))
    fails = []
    with tempfile.TemporaryDirectory() as tmp:
        png = out_png or os.path.join(tmp, "shot.png")
        r = run([f"--screenshot={png}", "--window-size=1280,2400", "file://" + os.path.abspath(page)])
        if not os.path.isfile(png):
            sys.exit(f"no screenshot: chromium said {r.stderr[-500:]}")
        w, h, bpp, rows = png_pixels(png)
        step = 3
        total = nonwhite = 0
        for y in range(0, h, step):
            row = rows[y]
            for x in range(0, w, step):
                px = row[x * bpp:x * bpp + 3]
                total += 1
                if min(px) < 235:
                    nonwhite += 1
        frac = nonwhite / max(total, 1)
        print(f"screenshot {w}×{h} px: {frac:.1%} of the pixels are not white")
        if w != 1280:
            fails.append(f"screenshot width {w} px, expected 1280")
        if frac < 0.02:
            fails.append(f"the page looks blank ({frac:.2%} non-white pixels)")

        probe = os.path.join(tmp, "probe.html")
        html = open(page, encoding="utf-8").read()
        script = ("<script>window.addEventListener('load',function(){var o=[];"
                  "document.querySelectorAll('figure svg').forEach(function(s){"
                  "var r=s.getBoundingClientRect();var v=s.viewBox.baseVal;"
                  "o.push([s.parentNode.id,r.width,r.height,v.width,v.height].join(':'));});"
                  "document.body.setAttribute('data-sizes',o.join(';'));});</script>")
        open(probe, "w", encoding="utf-8").write(html.replace("</body>", script + "</body>"))
        r = run(["--window-size=1280,2400", "--virtual-time-budget=5000", "--dump-dom",
                 "file://" + probe])
        m = re.search(r'data-sizes="([^"]*)"', r.stdout)
        if not m:
            sys.exit(f"could not read the figure sizes: {r.stderr[-500:]}")
        sizes = [s.split(":") for s in m.group(1).split(";") if s]
        if len(sizes) != len(svgs):
            fails.append(f"{len(sizes)} figures on the page, {len(svgs)} SVG files in {d}")
        for fid, rw, rh, vw, vh in sizes:
            rw, rh, vw, vh = map(float, (rw, rh, vw, vh))
            ok_w = 900 <= rw <= 1100
            ok_ratio = vh > 0 and abs((rh / rw) / (vh / vw) - 1) < 0.02
            print(f"figure {fid}: shown {rw:.0f}×{rh:.0f} px (SVG {vw:.0f}×{vh:.0f})"
                  + ("" if ok_w and ok_ratio else "  <-- wrong size"))
            if not (ok_w and ok_ratio):
                fails.append(f"figure {fid} shown at {rw:.0f}×{rh:.0f} px")
    if fails:
        for f in fails:
            print("FAIL:", f, file=sys.stderr)
        sys.exit(1)
    print(f"report {page}: {len(sizes)} figures, all checks passed")


if __name__ == "__main__":
    main()
