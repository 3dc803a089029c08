"""Renders a segflow report in a real browser (headless Chromium) and checks what a reader sees:
every figure loads and is drawn at a readable size, the tables are there, and the page fits a
narrow window without sideways scrolling (tables may scroll inside their own box).

    /usr/bin/python3 tests/browser/check_report.py --segflow build/bin/segflow --out DIR INPUT...
    /usr/bin/python3 tests/browser/check_report.py REPORT_DIR

The first form builds the report from INPUT... (`segflow report INPUT... -o DIR/report`) and then
checks it. Screenshots of the wide and the narrow window are left in DIR (or REPORT_DIR) as
screenshot_wide.png and screenshot_narrow.png, for a person to look at too.

What the browser measures comes from a probe script added to a copy of the page (probe.html,
beside index.html so the figures resolve): after the load event it writes a JSON summary into
the page, which Chromium's --dump-dom prints. The screenshots are checked for content too (a page
that renders blank or without any colour, i.e. without its plots, fails).

Exit status: 0 every check passed; 1 a check failed; 77 Chromium is missing (prints "SKIPPED: ...",
which CTest reports as skipped). Needs Chromium (Debian: chromium), which `scripts/setup.sh test`
installs, so the check runs in CI."""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

PROBE = r"""
<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var out = {
    viewport: window.innerWidth,
    page_width: document.documentElement.scrollWidth,
    images: imgs.length,
    broken: imgs.filter(function (i) { return !i.complete || i.naturalWidth === 0; }).map(function (i) { return i.getAttribute('src'); }),
    image_widths: imgs.map(function (i) { return i.getBoundingClientRect().width; }),
    tables: document.querySelectorAll('table').length,
    headings: document.querySelectorAll('h1, h2').length,
    wider_than_viewport: []
  };
  document.querySelectorAll('body *').forEach(function (e) {
    var r = e.getBoundingClientRect();
    var up = e.parentElement;
    if (up && up !== document.body && up.getBoundingClientRect().right > window.innerWidth + 1) return;  // the outermost only
    var cs = getComputedStyle(e);
    // a block whose text runs past its own box (a long unbroken word or path)
    var spills = cs.display === 'block' && cs.overflowX === 'visible' && e.scrollWidth > e.clientWidth + 1 &&
                 r.left + e.scrollWidth > window.innerWidth + 1;
    if ((r.right > window.innerWidth + 1 || spills) && cs.position !== 'fixed') {
      // inside a box that scrolls on its own it does not widen the page
      for (var p = e.parentElement; p; p = p.parentElement)
        if (/(auto|scroll)/.test(getComputedStyle(p).overflowX)) return;
      out.wider_than_viewport.push(e.tagName.toLowerCase() + (e.className ? '.' + e.className : '') + ' (' +
                                   Math.round(r.right) + ' px: ' + (e.textContent || '').slice(0, 40) + ')');
    }
  });
  var pre = document.createElement('pre');
  pre.id = 'segflow-probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def browser(exe, url, width, height, extra):
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
           "--disable-extensions", "--window-size=%d,%d" % (width, height), "--virtual-time-budget=10000"] + extra + [url]
    with tempfile.TemporaryDirectory() as profile:
        cmd.insert(1, "--user-data-dir=" + profile)
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    return r


def probe(exe, page_dir, width):
    html = open(os.path.join(page_dir, "index.html"), encoding="utf-8").read()
    probe_page = os.path.join(page_dir, "probe.html")
    with open(probe_page, "w", encoding="utf-8") as f:
        f.write(html.replace("</body>", PROBE + "</body>") if "</body>" in html else html + PROBE)
    try:
        r = browser(exe, "file://" + os.path.abspath(probe_page), width, 2000, ["--dump-dom"])
    finally:
        os.remove(probe_page)
    m = re.search(r'<pre id="segflow-probe">(.*?)</pre>', r.stdout, re.S)
    if not m:
        raise RuntimeError("the browser gave no probe result (exit %d): %s" % (r.returncode, r.stderr[-2000:]))
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"))


def screenshot(exe, page_dir, width, height, png):
    r = browser(exe, "file://" + os.path.abspath(os.path.join(page_dir, "index.html")), width, height,
                ["--screenshot=" + os.path.abspath(png)])
    if not os.path.exists(png):
        raise RuntimeError("no screenshot (exit %d): %s" % (r.returncode, r.stderr[-2000:]))


def screenshot_content(png):
    """Fractions of the pixels that are not near-white, and that are coloured (saturated: the
    plots' lines and markers; text and rules are grey)."""
    import matplotlib.image
    import numpy as np
    img = matplotlib.image.imread(png)[..., :3].astype(float)
    if img.max() > 1.0:
        img /= 255.0
    ink = (img.min(axis=2) < 0.9).mean()
    colour = ((img.max(axis=2) - img.min(axis=2)) > 0.3).mean()
    return ink, colour


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report_dir", nargs="?", help="a report folder holding index.html")
    ap.add_argument("--segflow", help="segflow binary: build the report from INPUT... first")
    ap.add_argument("--out", help="folder for the built report and the screenshots")
    ap.add_argument("--input", action="append", default=[], help="an input of segflow report (repeatable)")
    a = ap.parse_args()
    exe = chromium()
    if not exe:
        print("SKIPPED: no Chromium on PATH (Debian: apt-get install chromium); the report was not checked in a browser")
        return 77
    if a.segflow:
        if not a.out or not a.input:
            ap.error("--segflow needs --out and at least one --input")
        os.makedirs(a.out, exist_ok=True)
        page_dir = os.path.join(a.out, "report")
        r = subprocess.run([a.segflow, "report", *a.input, "-o", page_dir], capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            print("FAILED: segflow report exited %d:\n%s" % (r.returncode, r.stderr[-3000:]))
            return 1
        shots = a.out
    elif a.report_dir:
        page_dir = shots = a.report_dir
    else:
        ap.error("give a report folder, or --segflow --out --input ...")
    if not os.path.exists(os.path.join(page_dir, "index.html")):
        print("FAILED: no index.html in " + page_dir)
        return 1

    failures = []
    def check(ok, what):
        print(("  ok    " if ok else "  FAIL  ") + what)
        if not ok:
            failures.append(what)

    print("browser: " + subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip())
    wide, narrow = 1280, 500  # 500 px: the narrowest window headless Chromium lays out
    pw = probe(exe, page_dir, wide)
    pn = probe(exe, page_dir, narrow)
    print("wide window %d px: %s" % (wide, json.dumps(pw)))
    print("narrow window %d px: %s" % (narrow, json.dumps(pn)))
    check(pw["images"] > 0, "the page has figures (%d)" % pw["images"])
    check(not pw["broken"], "every figure loads (broken: %s)" % (pw["broken"] or "none"))
    check(pw["tables"] > 0, "the page has tables (%d)" % pw["tables"])
    check(pw["headings"] > 1, "the page has its section headings (%d)" % pw["headings"])
    check(all(w >= 300 for w in pw["image_widths"]), "figures drawn at least 300 px wide in the wide window (min %.0f px)"
          % min(pw["image_widths"] or [0]))
    check(all(w <= pn["viewport"] for w in pn["image_widths"]), "figures fit the narrow window (max %.0f px of %d)"
          % (max(pn["image_widths"] or [0]), pn["viewport"]))
    check(pw["page_width"] <= pw["viewport"] + 1, "no sideways scrolling in the wide window (page %d px, window %d px)"
          % (pw["page_width"], pw["viewport"]))
    check(pn["page_width"] <= pn["viewport"] + 1,
          "no sideways scrolling in the narrow window (page %d px, window %d px; too wide: %s)"
          % (pn["page_width"], pn["viewport"], ", ".join(sorted(set(pn["wider_than_viewport"])))[:300] or "nothing"))
    for width, height, name in ((wide, 2400, "screenshot_wide.png"), (narrow, 2400, "screenshot_narrow.png")):
        png = os.path.join(shots, name)
        screenshot(exe, page_dir, width, height, png)
        ink, colour = screenshot_content(png)
        check(ink > 0.02 and colour > 0.002,
              "%s is not blank: %.1f %% ink, %.2f %% colour (plots)" % (name, 100 * ink, 100 * colour))
    if failures:
        print("FAILED: %d browser check(s) of %s" % (len(failures), page_dir))
        return 1
    print("passed: %s renders in %s" % (page_dir, os.path.basename(exe)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
