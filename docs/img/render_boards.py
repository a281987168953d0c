#!/usr/bin/env python3
"""Side-by-side SVG of tagforge boards from `tagforge fab` output (top copper, outline, drills).

Usage: render_boards.py OUT.svg DIR1:STEM1:TITLE1 DIR2:STEM2:TITLE2 ...
Reads DIR/STEM-F_Cu.gtl (G36 regions, %LPD/%LPC), DIR/STEM-Edge_Cuts.gm1 and DIR/STEM.drl when
present; all boards at the same scale (mm). stdlib only; the Gerber reader is the one in
tests/data/hawkeye_board/extract_board_numbers.py.
"""
import os, re, sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "hawkeye_board"))
import extract_board_numbers as gerber  # noqa: E402


def outline(path):
    pts = [(int(x) * 1e-6, int(y) * 1e-6) for x, y in re.findall(r"X(-?\d+)Y(-?\d+)D0[12]", open(path).read())]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return min(xs), min(ys), max(xs), max(ys)


def drills(path):
    if not os.path.exists(path):
        return []
    txt = open(path).read()
    dia = {t: float(d) for t, d in re.findall(r"^(T\d+)C([0-9.]+)", txt, re.M)}
    out, tool = [], None
    for line in txt.splitlines():
        if re.match(r"^T\d+$", line):
            tool = line
        m = re.match(r"^X(-?[0-9.]+)Y(-?[0-9.]+)", line)
        if m and tool:
            out.append((float(m.group(1)), float(m.group(2)), dia[tool]))
    return out


def main():
    out, boards = sys.argv[1], [a.split(":", 2) for a in sys.argv[2:]]
    gap, title_h = 8.0, 7.0
    items, x0, height = [], 0.0, 0.0
    for d, stem, title in boards:
        lo_x, lo_y, hi_x, hi_y = outline(os.path.join(d, stem + "-Edge_Cuts.gm1"))
        regions = gerber.parse(open(os.path.join(d, stem + "-F_Cu.gtl")).read())[1]
        items.append((x0, lo_x, lo_y, hi_x, hi_y, regions, drills(os.path.join(d, stem + ".drl")), title))
        x0 += (hi_x - lo_x) + gap
        height = max(height, hi_y - lo_y)
    width = x0 - gap
    s = ['<svg xmlns="http://www.w3.org/2000/svg" viewBox="-2 %g %g %g" width="%dmm" height="%dmm">'
         % (-title_h, width + 4, height + title_h + 2, width + 4, height + title_h + 2),
         '<rect x="-2" y="%g" width="%g" height="%g" fill="white"/>' % (-title_h, width + 4, height + title_h + 2)]
    for ox, lx, ly, hx, hy, regions, holes, title in items:
        def tx(x): return ox + (x - lx)
        def ty(y): return (hy - y)
        s.append('<text x="%g" y="-2.5" font-family="sans-serif" font-size="3.2">%s (%.1f x %.1f mm)</text>'
                 % (ox, title, hx - lx, hy - ly))
        s.append('<rect x="%g" y="0" width="%g" height="%g" fill="#2e6b3a" stroke="black" stroke-width="0.15"/>'
                 % (ox, hx - lx, hy - ly))
        for r in regions:
            clear = isinstance(r, tuple)
            ring = r[1] if clear else r
            s.append('<path fill="%s" d="M%s Z"/>' % ("#2e6b3a" if clear else "#d9a441",
                                                         " L".join("%.4f %.4f" % (tx(x), ty(y)) for x, y in ring)))
        for x, y, dia in holes:
            s.append('<circle cx="%.4f" cy="%.4f" r="%.4f" fill="black"/>' % (tx(x), ty(y), dia / 2))
    s.append("</svg>")
    open(out, "w").write("\n".join(s) + "\n")


if __name__ == "__main__":
    main()
