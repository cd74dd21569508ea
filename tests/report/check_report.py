#!/usr/bin/python3
"""Renders a motionkit report in headless Chromium and checks that every figure is drawn.

Makes a small study (2 subjects: continuous recordings, one with a single uneven time step so
that its FIR comparison cannot be drawn, and a Fitts block, JA bands on), runs
`motionkit run` and `motionkit report`, and a movement-generation benchmark (`generate lasa`,
`benchmark-mg`, `report`), then for every page:
  1. loads a copy of the page with a script that records each figure's plot-area rectangle
     (chromium --dump-dom), and
  2. screenshots the page itself (chromium --screenshot) at the page's full height,
and requires, inside every figure's plot area, at least MIN_INK coloured pixels (the data are
drawn in colour; axes, grid and text are grey). As a control it blanks the data of one page's
figures and requires the check to flag every one of them. A figure the report could not draw
is a note naming the reason (data-figure-missing): each must be laid out visibly, with text.
Each subject page is then checked again with every trial beyond --max-trials opened (its
figures unpacked by the page's script from the files beside it): every trial is listed, and
each opened one draws its figures, with the same ink check.

usage: check_report.py MOTIONKIT_BINARY WORK_DIR
exit 0 when all figures are drawn, 1 otherwise, 77 (skipped) when Chromium is not installed.
"""
import csv
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--force-device-scale-factor=1"]
WIDTH = 1400
MIN_INK = 40  # coloured pixels a drawn figure has at least (a short thin curve has hundreds)

LAYOUT_SCRIPT = """<script>
function layout() {
const figures = [...document.querySelectorAll('figure.figure')].map(f => {
  const box = r => ({x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height});
  const legend = f.querySelector('svg g.legend rect');
  return Object.assign({id: f.dataset.figure, legend: legend ? box(legend.getBoundingClientRect()) : null},
                       box(f.querySelector('svg rect.plot-area').getBoundingClientRect()));
});
const missing = [...document.querySelectorAll('[data-figure-missing]')].map(m => {
  const r = m.getBoundingClientRect();
  return {id: m.dataset.figureMissing, text: m.textContent.trim(), w: r.width, h: r.height};
});
const pre = document.createElement('pre');
pre.id = 'layout';
pre.textContent = JSON.stringify({figures: figures, missing: missing, height: document.documentElement.scrollHeight});
document.body.appendChild(pre);
}
%s
</script>"""
# Opens every trial of the list whose figures are packed beside the page (and the groups
# holding them), then calls `then` once all are drawn.
OPEN_TRIALS = """const packed = [...document.querySelectorAll('details.trial[data-chunk]')];
for (const d of packed) for (let p = d; p; p = p.parentElement && p.parentElement.closest('details')) p.open = true;
const wait = () => packed.every(d => d.dataset.drawn) ? %s : setTimeout(wait, 50);
wait();"""
VIRTUAL_TIME = "--virtual-time-budget=20000"  # lets the packed scripts load and draw before the dump


def run(args, cwd):
    result = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if result.returncode not in (0, 2):
        sys.exit(f"{' '.join(args)} failed ({result.returncode}):\n{result.stderr}")
    return result


def chromium(args, profile):
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=180)


def read_png(path):
    """RGB(A) rows of an 8-bit PNG, decoded with zlib (no imaging library needed)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), f"unsupported PNG (depth {depth}, colour type {colour})"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def ink(image, box):
    """Coloured pixels (channel spread > 40) inside the box, 3 px in from its edges, outside
    its legend (whose swatches are coloured too)."""
    width, height, channels, rows = image
    x0, y0 = int(box["x"]) + 3, int(box["y"]) + 3
    x1, y1 = min(width, int(box["x"] + box["w"]) - 3), min(height, int(box["y"] + box["h"]) - 3)
    legend = box.get("legend")
    lx0 = ly0 = lx1 = ly1 = -1
    if legend:
        lx0, ly0 = int(legend["x"]) - 1, int(legend["y"]) - 1
        lx1, ly1 = int(legend["x"] + legend["w"]) + 2, int(legend["y"] + legend["h"]) + 2
    count = 0
    for y in range(max(0, y0), y1):
        row = rows[y]
        for x in range(max(0, x0), x1):
            if lx0 <= x < lx1 and ly0 <= y < ly1:
                continue
            r, g, b = row[x * channels], row[x * channels + 1], row[x * channels + 2]
            if max(r, g, b) - min(r, g, b) > 40:
                count += 1
    return count


def check_page(page, profile, open_trials=False):
    """(figures, the ids of blank ones, the notes of figures not drawn) of one report page;
    with `open_trials`, after opening every trial whose figures are drawn on opening."""
    directory, name = os.path.split(page)
    layout_page = os.path.join(directory, "layout-" + name)
    html = open(page, encoding="utf-8").read()
    script = LAYOUT_SCRIPT % (OPEN_TRIALS % "layout()" if open_trials else "layout();")
    open(layout_page, "w", encoding="utf-8").write(html.replace("</body>", script + "</body>"))
    timing = [VIRTUAL_TIME] if open_trials else []
    dom = chromium([f"--window-size={WIDTH},1000", *timing, "--dump-dom", "file://" + layout_page], profile).stdout
    os.remove(layout_page)
    match = re.search(r'<pre id="layout">(.*?)</pre>', dom, re.S)
    if not match:
        sys.exit(f"{page}: Chromium gave no layout (is the page valid HTML?)")
    layout = json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    height = min(16000, int(layout["height"]) + 20)
    shot = os.path.join(directory, "shot-" + name + ".png")
    shown = page
    if open_trials:
        shown = os.path.join(directory, "open-" + name)
        open(shown, "w", encoding="utf-8").write(
            html.replace("</body>", "<script>" + OPEN_TRIALS % "0" + "</script></body>"))
    chromium([f"--window-size={WIDTH},{height}", *timing, f"--screenshot={shot}", "file://" + shown], profile)
    if open_trials:
        os.remove(shown)
    image = read_png(shot)
    os.remove(shot)
    blank = [f["id"] for f in layout["figures"] if f["y"] + f["h"] <= height and ink(image, f) < MIN_INK]
    return layout["figures"], blank, layout["missing"]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    motionkit, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if not os.path.exists(CHROMIUM):
        print("SKIPPED: Chromium is not installed (apt-get install chromium)")
        sys.exit(77)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run([motionkit, "generate", "recording", "-o", "rec.csv", "--subjects", "2", "--trials", "3", "--noise-sd",
         "0.0003", "--seed", "21"], work)
    # S01's first recording with one time step of 6 ms among 5 ms ones: no FIR for its panels.
    rec = os.path.join(work, "rec.csv")
    text = open(rec, encoding="utf-8").read()
    uneven = text.replace("\nS01,recording001,0.005,", "\nS01,recording001,0.006,", 1)
    if uneven == text:
        sys.exit("rec.csv: no sample of S01/recording001 at t = 0.005 s to move")
    open(rec, "w", encoding="utf-8").write(uneven)
    run([motionkit, "generate", "fitts", "-o", "fitts.csv", "--subjects", "2", "--trials", "4", "--noise-sd",
         "0.0003", "--seed", "22"], work)
    run([motionkit, "run", "rec.csv", "fitts.csv", "--trials", "fitts.trials.csv", "--bands", "-o", "results.h5"],
        work)
    report = run([motionkit, "report", "results.h5", "-o", "report", "--max-trials", "3"], work)
    if report.returncode != 0:
        sys.exit(f"motionkit report failed:\n{report.stderr}")
    # A movement-generation benchmark file gives an index page of its own.
    run([motionkit, "generate", "lasa", "-o", "shape.mat", "--trials", "2", "--seed", "23"], work)
    run([motionkit, "benchmark-mg", "shape.mat", "--unit", "mm", "-o", "bench.h5", "--draws", "2"], work)
    bench = run([motionkit, "report", "bench.h5", "-o", os.path.join("report", "benchmark")], work)
    if bench.returncode != 0:
        sys.exit(f"motionkit report (benchmark) failed:\n{bench.stderr}")
    profile = os.path.join(work, "chromium-profile")
    pages = sorted(os.path.join(work, "report", p) for p in os.listdir(os.path.join(work, "report"))
                   if p.endswith(".html"))
    pages.append(os.path.join(work, "report", "benchmark", "index.html"))
    failed, total, ids, notes = False, 0, {}, {}
    for page in pages:
        figures, blank, missing = check_page(page, profile)
        total += len(figures)
        notes[os.path.relpath(page, os.path.join(work, "report"))] = {m["id"] for m in missing}
        hidden = [m["id"] for m in missing if not m["text"] or m["w"] <= 0 or m["h"] <= 0]
        if missing:
            print(f"{os.path.relpath(page, os.path.join(work, 'report'))}: not drawn, with the reason: "
                  f"{', '.join(m['id'] for m in missing)}; hidden or empty: {hidden or 'none'}")
        if hidden:
            failed = True
        ids[os.path.relpath(page, os.path.join(work, "report"))] = {f["id"] for f in figures}
        kinds = sorted({re.sub(r"^t\d+-|^(all|subject)-", "", f["id"]) for f in figures})
        print(f"{os.path.relpath(page, os.path.join(work, 'report'))}: {len(figures)} figures ({', '.join(kinds)}); blank: {blank or 'none'}")
        if not figures or blank:
            failed = True
    # The figures the issue asks for are there.
    wanted = {"index.html": {"all-u-norm", "all-d3-cv", "fitts-all"},
              "subject-S01.html": {"subject-u-norm", "subject-d3-cv", "fitts", "order1", "order2", "order3", "order4",
                                   "order5", "lambda-jerk", "lambda-error", "t0-path", "t0-speed", "t0-fits", "t0-d3"},
              "benchmark/index.html": {"benchmark-push", "benchmark-target", "benchmark-generalization",
                                       "benchmark-continuous", "tradeoff-jerk", "tradeoff-error"}}
    # The per-coordinate derivative panels of the 2-D recordings.
    wanted["subject-S01.html"] |= {f"order{n}-{c}" for n in range(1, 6) for c in "xy"}
    for page, figures in wanted.items():
        if not figures <= ids.get(page, set()):
            print(f"{page} lacks {sorted(figures - ids.get(page, set()))}")
            failed = True
    # Every trial beyond --max-trials is in its subject's list and, opened, draws its figures
    # from the packed scripts beside the page (the same four figures as an inline trial).
    inputs = {}  # subject → its trials in the inputs
    for name in ("rec.csv", "fitts.csv"):
        with open(os.path.join(work, name), encoding="utf-8") as f:
            for row in csv.DictReader(f):
                inputs.setdefault(row["subject"], set()).add(row["trial"])
    for subject_page in [p for p in pages if os.path.basename(p).startswith("subject-")]:
        rel = os.path.relpath(subject_page, os.path.join(work, "report"))
        trials = len(inputs[re.match(r"subject-(.*)\.html", os.path.basename(subject_page)).group(1)])
        html = open(subject_page, encoding="utf-8").read()
        listed = re.findall(r'<details class="trial" data-trial="(t\d+)"', html)
        packed = re.findall(r'<details class="trial" data-trial="(t\d+)" data-chunk=', html)
        figures, blank, missing = check_page(subject_page, profile, open_trials=True)
        drawn = {f["id"] for f in figures}
        lacking = [t for t in packed if not {t + "-path", t + "-speed"} <= drawn and
                   not any(m["id"].startswith(t) for m in missing)]
        print(f"{rel}: {len(listed)} trials listed, {len(packed)} drawn on opening: {len(figures)} figures "
              f"after opening; blank: {blank or 'none'}; lacking figures: {lacking or 'none'}")
        if len(listed) != trials or len(packed) != trials - 3 or blank or lacking:
            failed = True
        total += len(figures)
    # The figure that cannot be drawn says so.
    if "fir" not in notes.get("subject-S01.html", set()):
        print("subject-S01.html lacks the note in place of its FIR comparison (uneven sampling)")
        failed = True
    # Control: with the data removed, the check must flag every figure as blank.
    control = os.path.join(work, "report", "control.html")
    html = open(os.path.join(work, "report", "index.html"), encoding="utf-8").read()
    open(control, "w", encoding="utf-8").write(
        re.sub(r'(<g clip-path="url\(#[^"]*\)">).*?(</g>(?=<g class="legend">|</svg>))', r"\1\2", html, flags=re.S))
    figures, blank, _ = check_page(control, profile)
    os.remove(control)
    if len(blank) != len(figures):
        print(f"control: only {len(blank)} of {len(figures)} figures without data were flagged blank")
        failed = True
    print(f"{total} figures on {len(pages)} pages checked")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
