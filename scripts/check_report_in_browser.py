#!/usr/bin/env python3
"""Opens a report.html in headless Chromium as a reader would and checks what it shows.

Usage: scripts/check_report_in_browser.py DIR [--png OUT.png]

1. Screenshot at 1280 px width (Chromium's --screenshot); the image must not be blank: at least
   2 % of its pixels differ from white.
2. Layout: a copy of the page with a small inline script appended (the report itself has none)
   is loaded with --dump-dom; the script records each figure's rendered width and height. Every
   figure must be shown at the page's content width (900-1100 px at a 1280 px window) with the
   aspect ratio of its SVG (within 2 %), and there must be as many figures as SVG files.
3. No text of a figure runs off it, overlaps another text or covers a data mark (a vertex of
   a line, a marker, a bar's corner).
4. Front matter: the Study box, showing every numeric [limits] value of study.resolved.toml,
   and the "Assumptions and limitations" section come before the first figure; the std
   histogram draws the study's std limit on the raw force, labelled.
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


# Run in the loaded page: each figure's size; each text of a figure that runs off it, overlaps
# another text or covers a data mark (a vertex of a line or polygon, a marker's centre, a bar's
# corner; the light grid and the white canvas are not data); and the front matter's order
# (Study box, Assumptions section, first figure) with the Study box's text.
PROBE = r"""
window.addEventListener('load', function () {
  var sizes = [], overlaps = [];
  document.querySelectorAll('figure svg').forEach(function (s) {
    var r = s.getBoundingClientRect(), v = s.viewBox.baseVal, id = s.parentNode.id;
    sizes.push([id, r.width, r.height, v.width, v.height].join(':'));
    var boxes = [];
    s.querySelectorAll('text').forEach(function (t) {
      var b = t.getBoundingClientRect();
      if (b.width > 0 && t.textContent.trim()) boxes.push([b, t.textContent.trim()]);
    });
    boxes.forEach(function (b) {
      if (b[0].left < r.left - 1 || b[0].right > r.right + 1 || b[0].top < r.top - 1 ||
          b[0].bottom > r.bottom + 1) overlaps.push(id + ': "' + b[1] + '" runs off the figure');
    });
    var inside = function (b, x, y) {
      return x > b.left + 1 && x < b.right - 1 && y > b.top + 1 && y < b.bottom - 1;
    };
    for (var i = 0; i < boxes.length; i++) for (var j = i + 1; j < boxes.length; j++) {
      var a = boxes[i][0], c = boxes[j][0];
      var w = Math.min(a.right, c.right) - Math.max(a.left, c.left);
      var h = Math.min(a.bottom, c.bottom) - Math.max(a.top, c.top);
      if (w > 2 && h > 2) overlaps.push(id + ': "' + boxes[i][1] + '" on "' + boxes[j][1] + '"');
    }
    var marks = [];
    s.querySelectorAll('polyline, polygon, circle, rect, line').forEach(function (e) {
      var col = (e.getAttribute('stroke') || '') + (e.getAttribute('fill') || '');
      if (/E6E6E6|FFFFFF/i.test(col)) return;
      var m = e.getScreenCTM(), pts = [];
      if (e.points) for (var k = 0; k < e.points.numberOfItems; k++) {
        var p = e.points.getItem(k); pts.push([p.x, p.y]);
      } else if (e.tagName == 'circle') pts.push([e.cx.baseVal.value, e.cy.baseVal.value]);
      else if (e.tagName == 'rect') {
        var x = e.x.baseVal.value, y = e.y.baseVal.value;
        var w = e.width.baseVal.value, h = e.height.baseVal.value;
        pts.push([x, y], [x + w, y], [x, y + h], [x + w, y + h]);
      } else pts.push([e.x1.baseVal.value, e.y1.baseVal.value], [e.x2.baseVal.value, e.y2.baseVal.value]);
      pts.forEach(function (p) { marks.push([m.a * p[0] + m.c * p[1] + m.e, m.b * p[0] + m.d * p[1] + m.f]); });
    });
    boxes.forEach(function (b) {
      var hit = marks.filter(function (p) { return inside(b[0], p[0], p[1]); }).length;
      if (hit) overlaps.push(id + ': "' + b[1] + '" covers ' + hit + ' data point(s)');
    });
  });
  var top = function (sel) {
    var e = document.querySelector(sel);
    return e ? e.getBoundingClientRect().top + window.scrollY : -1;
  };
  var study = document.querySelector('section.study');
  var svgStd = document.querySelector('figure#histogram_std svg');
  document.body.setAttribute('data-sizes', sizes.join(';'));
  document.body.setAttribute('data-overlaps', overlaps.join(' ;; ').replace(/"/g, "'"));
  document.body.setAttribute('data-order', [top('section.study'), top('#assumptions'), top('figure')].join(':'));
  document.body.setAttribute('data-study', study ? study.innerText.replace(/\s+/g, ' ') : '');
  document.body.setAttribute('data-std-limit', svgStd ? svgStd.textContent.replace(/\s+/g, ' ') : '');
});
"""


def study_limits(d):
    """The [limits] table of DIR/study.resolved.toml (None without the file)."""
    import tomllib
    path = os.path.join(d, "study.resolved.toml")
    if not os.path.isfile(path):
        return None
    with open(path, "rb") as f:
        return tomllib.load(f).get("limits", {})


def attr(dom, name):
    m = re.search(name + r'="([^"]*)"', dom)
    return m.group(1) if m else None


def front_matter(d, dom, fails):
    """The Study box (with every numeric [limits] value) and the Assumptions section come before
    the first figure; the std histogram names the std limit where the study has one."""
    order = [float(v) for v in (attr(dom, "data-order") or "-1:-1:-1").split(":")]
    study, assumptions, figure = order
    print(f"front matter: Study box at {study:.0f} px, Assumptions at {assumptions:.0f} px, "
          f"first figure at {figure:.0f} px")
    if study < 0 or assumptions < 0:
        fails.append("no Study box or no Assumptions section")
    elif figure >= 0 and not (study < figure and assumptions < figure):
        fails.append("the Study box or the Assumptions section comes after the first figure")
    table = study_limits(d)
    if table is None:
        return
    limits = {k: v for k, v in table.items() if isinstance(v, (int, float))}
    text = attr(dom, "data-study") or ""
    for k, v in limits.items():
        shown = f"limits.{k} {v:g}"
        if shown not in text:
            fails.append(f"the Study box does not show {shown}")
    print(f"Study box shows {len(limits)} limits: "
          + ", ".join(f"{k} = {v:g}" for k, v in limits.items()))
    std = attr(dom, "data-std-limit")
    # a limit on the filtered std is not drawn on the raw std histogram
    raw = table.get("indicators", "raw") == "raw"
    if std and raw and ("std_max_ratio" in limits or "std_max_n" in limits):
        if "samples; std limit" not in std:
            fails.append("histogram_std does not draw the std limit")
        else:
            first = std[std.index("samples; std limit") + 9:]
            print("histogram_std draws the std limit: " + first[:first.find(" N", first.find("=")) + 2])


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
        script = "<script>" + PROBE + "</script>"
        open(probe, "w", encoding="utf-8").write(html.replace("</body>", script + "</body>"))
        r = run(["--window-size=1280,2400", "--virtual-time-budget=5000", "--dump-dom",
                 "file://" + probe])
        m = re.search(r'data-sizes="([^"]*)"', r.stdout)
        if not m:
            sys.exit(f"could not read the figure sizes: {r.stderr[-500:]}")
        sizes = [s.split(":") for s in m.group(1).split(";") if s]
        if len(sizes) != len(svgs):
            fails.append(f"{len(sizes)} figures on the page, {len(svgs)} SVG files in {d}")
        overlaps = [o for o in (attr(r.stdout, "data-overlaps") or "").split(" ;; ") if o]
        for o in overlaps:
            print("overlap:", o)
            fails.append(f"text overlapping or cut off in {o.split(':')[0]}")
        print(f"overlap of text with text or data: {len(overlaps)}")
        front_matter(d, r.stdout, fails)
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
