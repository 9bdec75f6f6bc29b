"""What a person looks at (issue #17), checked as a person would.

1. Every SVG the tool wrote under the given folders has round tick labels on each axis (read
   back from its text: steps of 1, 2 or 5 times a power of ten, or powers of ten on a log
   axis), a title, and axis names with units ("[...]").
2. The sweep's report, index.html, rendered by headless Chromium: no console error, a PNG
   screenshot that is not blank (pixel variance) and shows the front (its blue line), every
   link an anchor of the page that exists, nothing loaded from outside the page.
3. A sweep's progress in a log (stderr not a terminal) has no carriage returns.

Usage: python python/report_check.py CODESIGN REPORT_HTML SCREENSHOT_PNG SVG_DIR...
Exits non-zero on any failure; the last line is 'N passed, N failed'.
"""

import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

from checks import check, finish





def is_round(values, log=False):
    if len(values) < 2:
        return False
    if log:
        return all(v > 0 and abs(math.log10(v) - round(math.log10(v))) < 1e-9 for v in values)
    step = values[1] - values[0]
    if step <= 0:
        return False
    mag = 10 ** math.floor(math.log10(step))
    m = step / mag
    if not any(abs(m - k) < 1e-6 for k in (1, 2, 5, 10)):
        return False
    return all(abs(b - a - step) < 1e-6 * step for a, b in zip(values, values[1:])) and all(
        abs(v / step - round(v / step)) < 1e-6 for v in values)


def ticks(svg):
    """(y tick groups, one per panel; x ticks) from plotters' text elements."""
    ys, xs, last = [], [], None
    for attrs, text in re.findall(r"<text([^>]*)>\s*([^<]*?)\s*</text>", svg):
        try:
            v = float(text)
        except ValueError:
            continue
        a = dict(re.findall(r'([\w-]+)="([^"]*)"', attrs))
        if a.get("text-anchor") == "end":
            y = float(a.get("y", 0))
            if last is None or y > last:
                ys.append([])
            last = y
            ys[-1].append(v)
        elif a.get("text-anchor") == "middle" and a.get("dy") == "0.76em":
            xs.append(v)
    return ys, xs


def svgs(dirs):
    for d in dirs:
        for root, _, files in os.walk(d):
            for f in sorted(files):
                if f.endswith(".svg"):
                    yield os.path.join(root, f)


def check_svgs(dirs):
    files = list(svgs(dirs))
    check("SVG files to read back", len(files) >= 6, f"{len(files)} under {', '.join(dirs)}")
    bad = []
    for f in files:
        s = open(f).read()
        ys, xs = ticks(s)
        # a frequency axis is logarithmic: its ticks are powers of ten
        log = "f [Hz]" in s
        names = re.findall(r"<text[^>]*>\s*([^<]*\[[^<\]]+\][^<]*?)\s*</text>", s)
        ok = ys and all(is_round(sorted(y)) for y in ys) and is_round(sorted(xs), log) and len(names) >= 2
        if not ok:
            bad.append(f"{f}: y {ys} x {xs} axis names {names}")
    check("every SVG: round tick labels on every axis, both axes named with units", not bad, "; ".join(bad)[:800] or f"{len(files)} files")


def png_pixels(path):
    """(width, height, rows of RGB tuples) of an 8-bit non-interlaced PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), f"PNG depth {depth} colour type {ctype}"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, prev, rows = zlib.decompress(idat), w * bpp, bytearray(w * bpp), []
    for r in range(h):
        f, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            p = a + b - c
            pred = [0, a, b, (a + b) // 2, a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else (b if abs(p - b) <= abs(p - c) else c)][f]
            line[i] = (line[i] + pred) & 0xFF
        rows.append([tuple(line[i:i + 3]) for i in range(0, stride, bpp)])
        prev = line
    return w, h, rows


def chromium():
    for c in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(c):
            return c
    return None


def check_report(html, shot):
    page = open(html).read()
    ids = set(re.findall(r'\bid="([^"]+)"', page))
    hrefs = re.findall(r'\bhref="([^"]*)"', page)
    broken = [h for h in hrefs if not h.startswith("#") or h[1:] not in ids]
    check("every link of the report is an anchor of the page that exists", hrefs and not broken, f"{len(hrefs)} links" + (f"; broken: {broken[:5]}" if broken else ""))
    external = re.findall(r'\b(?:src|href)="(?:https?:|file:|//)[^"]*"', page)
    check("the report is self-contained (nothing loaded from elsewhere)", not external, str(external[:3]))
    front_links = [h for h in hrefs if h.startswith("#point-")]
    check("the front's points link to their time series", len(front_links) >= 2 and all(h[1:] in ids for h in front_links), f"{len(set(front_links))} points")
    verdicts = re.findall(r"<td>(stable|UNSTABLE) \(rho ([0-9.]+)\)</td>", page)
    check("every front point shows its linear closed loop's verdict and spectral radius, all stable below 1",
          len(verdicts) == len(set(front_links)) and all(v == "stable" and float(r) < 1 for v, r in verdicts), str(verdicts[:3]))
    exe = chromium()
    check("headless Chromium is installed", exe is not None)
    if not exe:
        return
    with tempfile.TemporaryDirectory() as profile:
        if os.path.exists(shot):
            os.remove(shot)
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
               "--hide-scrollbars", "--window-size=1000,1400", f"--screenshot={os.path.abspath(shot)}", "file://" + os.path.abspath(html)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    console = [l for l in p.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]
    errors = [l for l in console if "ERROR" in l or "Uncaught" in l or "Failed to load" in l]
    check("Chromium: no console error on the report", not errors, " | ".join(errors)[:500] or f"{len(console)} console messages")
    check("Chromium wrote the screenshot (it exits 0 even when it did not)", os.path.exists(shot) and os.path.getsize(shot) > 1000, shot)
    if not os.path.exists(shot):
        return
    w, h, rows = png_pixels(shot)
    lum = [sum(px) / 3 for row in rows[::4] for px in row[::4]]
    mean = sum(lum) / len(lum)
    var = sum((x - mean) ** 2 for x in lum) / len(lum)
    check("the screenshot is not blank (pixel variance)", var > 50, f"{w}x{h}, variance {var:.0f}")
    blue = sum(1 for row in rows for (r, g, b) in row if abs(r - 0x1f) < 40 and abs(g - 0x77) < 40 and abs(b - 0xb4) < 40)
    check("the screenshot shows the front (its blue staircase and points)", blue > 500, f"{blue} front-blue pixels")


def check_log(codesign):
    with tempfile.TemporaryDirectory() as tmp:
        p = subprocess.run([codesign, "pareto", "--method", "ga", "--caps", "3", "--population", "30", "--max-generations", "5", "--no-verify",
                            "--nsga2", "--nsga2-generations", "3", "--out", tmp], capture_output=True, text=True, timeout=300)
    log = p.stdout + p.stderr
    lines = [l for l in p.stderr.splitlines() if l.startswith("cap ")]
    check("a sweep's log has no carriage returns, one progress line per cap", p.returncode == 0 and "\r" not in log and len(lines) == 3, f"{len(lines)} cap lines")
    ns = [l for l in p.stderr.splitlines() if l.startswith("NSGA-II: generation")]
    check("--nsga2 in a log: its closing progress line, no carriage return", ns == [l for l in ns if "3/3" in l] and len(ns) == 1, " | ".join(ns))


def main():
    codesign, html, shot, dirs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    check_svgs(dirs)
    check_report(html, shot)
    check_log(codesign)
    finish()


if __name__ == "__main__":
    main()
