#!/usr/bin/env python3
"""ctest report_render_chromium: the bundled example's design report, end to end.

1. `tagforge design examples/requirements_millisign.json -o W/design` (writes report.html),
   a small readability map into the folder, then `tagforge report W/design -o W/report.html`
   twice (byte-identical) and once for a sar scenario.
2. The HTML parses (html.parser, balanced elements), has the expected section headings, a
   caption under every figure, and references nothing external (no http:, https:, //, src=,
   @import, url(, <script>, <link>, <img>).
3. Headless Chromium screenshots the page; the PNG is decoded (pngutil, zlib only) and must not
   be blank: luminance variance, non-background pixels and coloured (plot) pixels.
4. Bad input exits 2, writes no file and leaves an earlier file intact.
Standard library only.
"""
import argparse
import html.parser
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pngutil  # noqa: E402

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
DESIGN_HEADINGS = [
    "Design summary",
    "Tag geometry",
    "RCS of the tag",
    "RCS of one mounted CR (the n_y step's map)",
    "Design trade-offs (CR size and side ratio)",
    "Readability map (slant-range readout)",
    "Design rules",
    "Slant-range readout: range-power profile",
]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, flush=True)
    return cond


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.h2, self.figures, self.captions = [], [], [], 0, 0
        self.external, self.svg_text, self._in_h2, self._buf = [], 0, False, ""

    def _attrs(self, tag, attrs):
        for k, v in attrs:
            v = v or ""
            if k in ("src", "href", "srcset", "xlink:href", "action", "data") and not v.startswith("#"):
                self.external.append(f"<{tag} {k}={v!r}>")
            lv = v.strip().lower()
            if lv.startswith(("http:", "https:", "//", "file:", "ftp:")) or "url(" in lv:
                self.external.append(f"<{tag} {k}={v!r}>")
        if tag in ("script", "link", "img", "iframe", "object", "embed", "image", "use"):
            self.external.append(f"<{tag}>")

    def handle_starttag(self, tag, attrs):
        self._attrs(tag, attrs)
        if tag == "figure":
            self.figures += 1
        elif tag == "figcaption":
            self.captions += 1
        elif tag == "h2":
            self._in_h2, self._buf = True, ""
        if tag == "text":
            self.svg_text += 1
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self._attrs(tag, attrs)

    def handle_endtag(self, tag):
        if tag == "h2":
            self._in_h2 = False
            self.h2.append(self._buf.strip())
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes <{self.stack[-1] if self.stack else 'nothing'}> at {self.getpos()}")
            return
        self.stack.pop()

    def handle_data(self, data):
        if self._in_h2:
            self._buf += data


def parse_html(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    p = Page()
    p.feed(text)
    p.close()
    check(not p.errors, f"{path}: unbalanced elements: {p.errors[:3]}")
    check(not p.stack, f"{path}: elements left open: {p.stack[:5]}")
    check(text.startswith("<!DOCTYPE html>"), f"{path}: no doctype")
    for bad in ("http:", "https:", "@import", "url(", "<script", "src="):
        check(bad not in text, f"{path}: contains {bad!r}")
    check(not p.external, f"{path}: external references {p.external[:3]}")
    check(p.figures == p.captions, f"{path}: {p.figures} figures but {p.captions} captions")
    return p, text


def run(cmd, **kw):
    t = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    print(f"[{time.time() - t:5.1f} s] rc={r.returncode} {' '.join(cmd)}", flush=True)
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tagforge", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--chromium", default="")
    a = ap.parse_args()
    tf, src, w = a.tagforge, a.source, a.work
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    design = os.path.join(w, "design")

    r = run([tf, "-q", "design", os.path.join(src, "examples/requirements_millisign.json"), "-o", design])
    check(r.returncode == 0, f"tagforge design failed: {r.stderr[-500:]}")
    if not check(os.path.exists(os.path.join(design, "report.html")), "tagforge design wrote no report.html"):
        return 1
    p, _ = parse_html(os.path.join(design, "report.html"))
    check("Design rules" in p.h2 and "Readability map (slant-range readout)" not in p.h2,
          f"design's own report: headings {p.h2}")
    r = run([tf, "-q", "readout", "slant", os.path.join(design, "design.json"), "--range", "10", "--theta", "35:55:20",
             "--phi", "-10:10:10", "--frames", "2", "--cr-map", os.path.join(design, "cr_rcs.csv"),
             "-o", os.path.join(design, "readability.csv")])
    check(r.returncode == 0, f"readability map failed: {r.stderr[-500:]}")

    out = os.path.join(w, "report.html")
    r = run([tf, "-q", "report", design, "-o", out, "--json"])
    if not check(r.returncode == 0, f"tagforge report failed: {r.stderr[-800:]}"):
        return 1
    j = json.loads(r.stdout)
    check([s["heading"] for s in j["sections"]] == DESIGN_HEADINGS, f"--json sections {j['sections']}")
    check(j["figures"] >= 14, f"only {j['figures']} figures")
    p, text = parse_html(out)
    check(p.h2 == DESIGN_HEADINGS, f"headings {p.h2}")
    check(p.svg_text > 200, f"only {p.svg_text} SVG text elements (axis labels, ticks)")
    for want in ("theta (deg)", "phi (deg)", "RCS VV (dBsm)", "max - 5 dB", "phi_width (deg)", "edge length a / lambda (-)",
                 "detection rate (-)", "rate = 0.9", "slant range (m)", "power (dBm)", "range FFT (baseline)",
                 "Root-MUSIC roots, cluster 0", "true ranges of the", "footprint x", "rays per wavelength", "seed 1",
                 "79 GHz", "Top view", "Side view"):
        check(want in text, f"report lacks {want!r}")
    out2 = os.path.join(w, "report2.html")
    run([tf, "-q", "report", design, "-o", out2])
    with open(out2, encoding="utf-8") as f:
        check(f.read() == text, "the same input gave a different report")

    # Readout scenarios run in-process.
    scen = os.path.join(w, "scenarios.html")
    # (the fsk section has its own GoogleTest; the sar scenario is fast)
    r = run([tf, "-q", "report", os.path.join(src, "examples/sar_fig2a.json"), "-o", scen])
    check(r.returncode == 0, f"scenario report failed: {r.stderr[-500:]}")
    if os.path.exists(scen):
        ps, st = parse_html(scen)
        check(any(h.startswith("UHF-RFID SAR") for h in ps.h2), f"scenario headings {ps.h2}")
        for want in ("C_AP (-)", "true position", "estimate", "CDF (-)", "localization error (cm)"):
            check(want in st, f"scenario report lacks {want!r}")

    # Bad input: exit 2, message names the file, no output, an earlier file intact.
    bad_csv = os.path.join(w, "bad.csv")
    with open(bad_csv, "w") as f:
        f.write("a,b\n1,2\n")
    keep = os.path.join(w, "keep.html")
    with open(keep, "w") as f:
        f.write("old")
    for args, target in (([bad_csv], keep), ([os.path.join(w, "missing.json")], os.path.join(w, "none.html")),
                         ([design, bad_csv], os.path.join(w, "none2.html"))):
        r = run([tf, "report", *args, "-o", target])
        check(r.returncode == 2, f"bad input {args}: exit {r.returncode}")
        check(r.stderr.startswith("error: "), f"bad input {args}: message {r.stderr[:200]!r}")
        if target == keep:
            with open(keep) as f:
                check(f.read() == "old", "a failed report damaged the earlier file")
        else:
            check(not os.path.exists(target), f"bad input {args} wrote {target}")

    # Headless Chromium.
    chromium = a.chromium or shutil.which("chromium") or shutil.which("chromium-browser")
    if not check(bool(chromium) and os.path.exists(chromium), "chromium not found (Debian package chromium)"):
        return 1
    shot = os.path.join(w, "report.png")
    profile = os.path.join(w, "chromium-profile")
    r = run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--user-data-dir={profile}",
             "--window-size=1100,4200",
             # Half-scale pixels: the pure-Python PNG decoder reads a quarter of the bytes.
             "--force-device-scale-factor=0.5", f"--screenshot={shot}", "file://" + os.path.abspath(out)], timeout=150)
    if not check(os.path.exists(shot), f"chromium wrote no screenshot (rc {r.returncode}): {r.stderr[-500:]}"):
        return 1
    width, height, channels, rows = pngutil.decode(shot)
    check((width, height) == (550, 2100), f"screenshot is {width} x {height}")
    mean, var, ink = pngutil.luminance_stats(width, height, channels, rows, step=2)
    coloured = 0
    for y in range(0, height, 2):
        row = rows[y]
        for x in range(0, width, 2):
            px = row[x * channels:x * channels + 3]
            if channels >= 3 and max(px) - min(px) > 40:
                coloured += 1
    print(f"screenshot {width} x {height}: mean luminance {mean:.1f}, variance {var:.1f}, non-background {ink:.3f}, "
          f"coloured samples {coloured}", flush=True)
    check(var > 300, f"screenshot looks blank: luminance variance {var:.1f}")
    check(ink > 0.03, f"screenshot looks blank: {ink:.3f} of the pixels differ from the background")
    check(coloured > 500, f"only {coloured} coloured samples: the SVG plots did not render")
    if failures:
        print(f"{len(failures)} check(s) failed", flush=True)
        return 1
    print("report render test passed", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
