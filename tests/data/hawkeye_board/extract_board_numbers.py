#!/usr/bin/env python3
"""Read the Hawkeye tag's Gerbers (RS-274X, as exported by Ansoft Designer) and print the
numbers tagforge's tests compare against: board outline, patch centres and sizes, copper
areas, via positions and diameters, line widths.

Usage: extract_board_numbers.py GERBER_ZIP [--svg OUT.svg]
Only the numbers are kept (board_numbers.json); none of the authors' files are stored here.
Written for tagforge (stdlib only). Handles the subset the files use: %FS/%MO/%AD (C, R),
G01/G02/G03 with I/J (G75 multi-quadrant), G36/G37 regions, D01/D02/D03, %LPD%.
"""
import json, math, re, sys, zipfile

ARC_STEP = math.radians(2.0)  # chord angle when arcs are flattened for areas


def parse(text):
    fs = re.search(r"%FSLAX(\d)(\d)Y(\d)(\d)\*", text)
    dec = int(fs.group(2)) if fs else 5
    scale = 10.0 ** -dec
    assert "MOMM" in text, "only mm files"
    aps = {}
    for m in re.finditer(r"%ADD(\d+)([CR]),\s*([0-9.]+)(?:X([0-9.]+))?\*%", text):
        aps[int(m.group(1))] = (m.group(2), float(m.group(3)), float(m.group(4) or 0))
    regions, flashes = [], []
    cur, ap, mode, x, y = None, None, 1, 0.0, 0.0
    # Polarity: a clear (%LPC%) region is kept as ("clear", ring) and cut by raster_area.
    body = re.sub(r"%LP([DC])\*%", lambda m: "LP" + m.group(1) + "*", text)
    body = re.sub(r"%[^%]*%", "", body)
    clear = False
    for cmd in body.replace("\n", "").split("*"):
        if not cmd or cmd.startswith("G04"):
            continue
        if cmd in ("LPD", "LPC"):
            clear = cmd == "LPC"; continue
        m = re.match(r"G54D(\d+)$", cmd) or re.match(r"D(\d+)$", cmd)
        if m and int(m.group(1)) >= 10:
            ap = int(m.group(1)); continue
        if cmd == "G36":
            cur = []; continue
        if cmd == "G37":
            regions += [("clear", c) if clear else c for c in cur if len(c) > 2]; cur = None; continue
        if cmd in ("G75", "M02", "G01", "G02", "G03"):
            if cmd != "G75" and cmd != "M02":
                mode = int(cmd[1:])
            continue
        m = re.match(r"(?:G0([123]))?(?:X(-?\d+))?(?:Y(-?\d+))?(?:I(-?\d+))?(?:J(-?\d+))?D0([123])$", cmd)
        if not m:
            raise ValueError("unhandled command: " + cmd)
        if m.group(1):
            mode = int(m.group(1))
        nx = int(m.group(2)) * scale if m.group(2) else x
        ny = int(m.group(3)) * scale if m.group(3) else y
        i = int(m.group(4)) * scale if m.group(4) else 0.0
        j = int(m.group(5)) * scale if m.group(5) else 0.0
        d = int(m.group(6))
        if d == 3:
            flashes.append((ap, nx, ny))
        elif d == 2:
            if cur is not None:
                cur.append([(nx, ny)])
        elif cur is not None:
            pts = cur[-1]
            if mode == 1:
                pts.append((nx, ny))
            else:
                cx, cy = x + i, y + j
                a0 = math.atan2(y - cy, x - cx); a1 = math.atan2(ny - cy, nx - cx)
                r = math.hypot(x - cx, y - cy)
                if mode == 3:  # counter-clockwise
                    while a1 <= a0: a1 += 2 * math.pi
                else:
                    while a1 >= a0: a1 -= 2 * math.pi
                if abs(nx - x) < 1e-9 and abs(ny - y) < 1e-9:
                    a1 = a0 + (2 * math.pi if mode == 3 else -2 * math.pi)
                k = max(1, int(abs(a1 - a0) / ARC_STEP))
                for s in range(1, k + 1):
                    a = a0 + (a1 - a0) * s / k
                    pts.append((cx + r * math.cos(a), cy + r * math.sin(a)))
                pts[-1] = (nx, ny)
        x, y = nx, ny
    return aps, regions, flashes


def shoelace(p):
    return 0.5 * sum(p[k][0] * p[k - 1][1] - p[k - 1][0] * p[k][1] for k in range(len(p)))


def raster_area(polys, lo, hi, cell, png=None):
    """Union area of even-odd-filled polygons on a scanline grid (checks overlaps)."""
    nx = int(round((hi[0] - lo[0]) / cell)); ny = int(round((hi[1] - lo[1]) / cell))
    total = 0
    img = []
    for r in range(ny - 1, -1, -1):
        yc = lo[1] + (r + 0.5) * cell
        spans, cuts = [], []
        for idx, poly in enumerate(polys):
            target = spans
            if isinstance(poly, tuple):
                target, poly = cuts, poly[1]
            xs = []
            for k in range(len(poly)):
                a, b = poly[k - 1], poly[k]
                if (a[1] <= yc) != (b[1] <= yc):
                    xs.append(a[0] + (yc - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
            xs.sort()
            target += [(xs[q], xs[q + 1]) for q in range(0, len(xs) - 1, 2)]
        row = bytearray(nx)
        for val, group in ((1, spans), (0, cuts)):
            for a, b in group:
                c0 = max(0, int(math.ceil((a - lo[0]) / cell - 0.5))); c1 = min(nx, int(math.floor((b - lo[0]) / cell - 0.5)) + 1)
                for c in range(c0, c1):
                    row[c] = val
        total += sum(row)
        img.append(bytes(255 * (1 - v) for v in row))
    if png:
        write_png(png, img, nx)
    return total * cell * cell


def write_png(path, rows, nx):
    import struct, zlib
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", nx, len(rows), 8, 0, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def edges_of(p):
    return [(p[k - 1], p[k]) for k in range(len(p))]


def point_in(polys, x, y):
    for p in polys:
        cnt = 0
        for k in range(len(p)):
            a, b = p[k - 1], p[k]
            if (a[1] <= y) != (b[1] <= y) and a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) > x:
                cnt += 1
        if cnt % 2:
            return True
    return False


def copper_runs(polys, fixed, lo, hi, step, along_x):
    """Copper intervals [start, end] (mm) on a probe line: y = fixed (along_x) or x = fixed."""
    out, cur, v = [], None, lo
    while v <= hi + 1e-9:
        on = point_in(polys, v, fixed) if along_x else point_in(polys, fixed, v)
        if on and cur is None:
            cur = v
        if not on and cur is not None:
            out.append([round(cur, 3), round(v - step, 3)]); cur = None
        v += step
    if cur is not None:
        out.append([round(cur, 3), round(hi, 3)])
    return out


# Probe lines (mm, Gerber frame) through the routing lanes, a coupler and the bias network.
PROBES = [("y", -32.0), ("x", -34.0), ("y", -57.6), ("y", -58.6), ("x", -42.9), ("y", -60.0), ("y", -40.0), ("y", -57.0), ("y", -63.0)]


def find_patches(polys, size_x, size_y, tol=0.005):
    """Every horizontal edge of length size_x is the top or bottom edge of a patch (the patches'
    other edges are cut by the notch, the coupler or the bias stub); the patch lies on the side
    that is copper, size_y deep. Returns the distinct rectangles."""
    found = {}
    for p in polys:
        for a, b in edges_of(p):
            if abs(a[1] - b[1]) < 1e-6 and abs(abs(a[0] - b[0]) - size_x) < tol:
                x0 = min(a[0], b[0]); xm = x0 + 0.5 * size_x
                for s in (+1, -1):
                    yc = a[1] + s * 0.5 * size_y
                    # copper at the centre and just inside the opposite edge: a full-size patch
                    if point_in(polys, xm - 0.25 * size_x, yc) and point_in(polys, x0 + 0.05, a[1] + s * (size_y - 0.05)):
                        found[(round(xm, 4), round(yc, 4))] = (x0, x0 + size_x, yc - 0.5 * size_y, yc + 0.5 * size_y)
    return list(found.values())


def main():
    zpath = sys.argv[1]
    z = zipfile.ZipFile(zpath)
    layers = {n.split(".")[0]: z.read(n).decode() for n in z.namelist()}
    res = {}
    aps, _, fl = parse(layers["OUTLINE"])
    (kind, wx, wy), (_, ox, oy) = aps[fl[0][0]], fl[0]
    res["outline_mm"] = {"x_lo": ox - wx / 2, "x_hi": ox + wx / 2, "y_lo": oy - wy / 2, "y_hi": oy + wy / 2}
    _, top, _ = parse(layers["TOP"])
    _, bot, _ = parse(layers["BOTTOM"])
    vaps, _, vias = parse(layers["VIA"])
    lo = (res["outline_mm"]["x_lo"], res["outline_mm"]["y_lo"]); hi = (res["outline_mm"]["x_hi"], res["outline_mm"]["y_hi"])
    res["top_regions"] = len(top)
    res["top_copper_area_mm2_shoelace"] = sum(abs(shoelace(p)) for p in top)
    res["top_copper_area_mm2_raster"] = raster_area(top, lo, hi, float(sys.argv[sys.argv.index("--raster") + 1]), sys.argv[sys.argv.index("--png") + 1] if "--png" in sys.argv else None) if "--raster" in sys.argv else None
    res["bottom_copper_area_mm2"] = sum(abs(shoelace(p)) for p in bot)
    res["patches"] = []
    for x0, x1, y0, y1 in find_patches(top, 3.2, 4.2):
        # fed edge: the notch gap beside the centred feed line (no copper 0.3 mm inside the edge,
        # 0.31 mm off the centre line)
        ym = 0.5 * (y0 + y1) + 0.31
        fed = "+x" if not point_in(top, x1 - 0.3, ym) else ("-x" if not point_in(top, x0 + 0.3, ym) else "?")
        res["patches"].append({"centre_mm": [round(0.5 * (x0 + x1), 5), round(0.5 * (y0 + y1), 5)],
                               "size_x_mm": round(x1 - x0, 5), "size_y_mm": round(y1 - y0, 5), "fed_edge": fed})
    res["patches"].sort(key=lambda p: (p["centre_mm"][1], p["centre_mm"][0]))
    res["vias"] = [{"centre_mm": [round(x, 5), round(y, 5)], "diameter_mm": vaps[a][1]} for a, x, y in vias]
    res["vias"].sort(key=lambda v: (v["centre_mm"][1], v["centre_mm"][0]))
    res["probes_step_mm"] = 0.025
    res["probes"] = [{"line": "%s = %g" % (k, v), "copper_mm": copper_runs(top, v, -66.0, 0.0, 0.025, k == "y")} for k, v in PROBES]
    # Segment lengths / widths: histogram of parallel-edge distances is done by hand below.
    hist = {}
    for p in top:
        for a, b in edges_of(p):
            L = round(math.hypot(b[0] - a[0], b[1] - a[1]), 4)
            hist[L] = hist.get(L, 0) + 1
    res["top_edge_length_histogram_mm"] = dict(sorted(hist.items(), key=lambda kv: -kv[1])[:40])
    if "--svg" in sys.argv:
        out = sys.argv[sys.argv.index("--svg") + 1]
        with open(out, "w") as f:
            f.write('<svg xmlns="http://www.w3.org/2000/svg" viewBox="%g %g %g %g">\n' % (lo[0], -hi[1], hi[0] - lo[0], hi[1] - lo[1]))
            f.write('<rect x="%g" y="%g" width="%g" height="%g" fill="#2a5"/>\n' % (lo[0], -hi[1], hi[0] - lo[0], hi[1] - lo[1]))
            for p in top:
                f.write('<path fill="#c83" fill-rule="evenodd" d="M' + " L".join("%g %g" % (x, -y) for x, y in p) + ' Z"/>\n')
            for v in res["vias"]:
                f.write('<circle cx="%g" cy="%g" r="%g" fill="black"/>\n' % (v["centre_mm"][0], -v["centre_mm"][1], v["diameter_mm"] / 2))
            f.write("</svg>\n")
    json.dump(res, sys.stdout, indent=1)


if __name__ == "__main__":
    main()
