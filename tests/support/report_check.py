#!/usr/bin/env python3
"""Opens every index.html under a report directory in headless Chromium and fails unless each
page loaded whole: every image decoded (naturalWidth > 0), every video has its first frame
decoded (readyState >= HAVE_CURRENT_DATA, videoWidth > 0, no media error), no console error,
no uncaught exception, no failed request and no request off the local disk, every link, image
and movie named by a relative path to a file inside the directory, and a screenshot of each
page that is not blank. The screenshots are kept in SHOTS/ (the page's path, '/' as '_').

Usage: report_check.py CHROMIUM REPORT_DIR SHOTS_DIR

Why the DevTools protocol over --remote-debugging-pipe: it needs no port (nothing to collide
with between parallel test runs), no WebSocket library and no package from outside Debian (the
standard library talks to file descriptors 3 and 4), and it reports console messages, failed
requests and media state as events, which --dump-dom and --screenshot cannot.
"""
import base64
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.parse
import zlib

PAGE_TIMEOUT = 60.0  # seconds for one page to load, its videos included (slow shared CI)


class Browser:
    def __init__(self, chromium):
        self.profile = tempfile.mkdtemp(prefix="granseg-chromium-")
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()

        def fds():
            # the protocol's descriptors: 3 is read by the browser, 4 written
            a, b = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--no-default-browser-check", "--disable-background-networking",
             "--disable-extensions", "--disable-sync", "--mute-audio", "--hide-scrollbars",
             "--autoplay-policy=no-user-gesture-required", "--remote-debugging-pipe",
             "--user-data-dir=" + self.profile, "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            close_fds=False, preexec_fn=fds)
        os.close(to_child_r)
        os.close(from_child_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read_message(self, deadline):
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("the browser did not answer in time")
            ready, _, _ = select.select([self.from_child], [], [], left)
            if ready:
                chunk = os.read(self.from_child, 1 << 20)
                if not chunk:
                    raise RuntimeError("the browser closed its pipe (it exited %s)"
                                       % self.proc.poll())
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None, timeout=PAGE_TIMEOUT):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError("%s: %s" % (method, m["error"]))
                return m.get("result", {})
            if "method" in m:
                self.events.append(m)

    def wait_event(self, method, timeout=PAGE_TIMEOUT):
        deadline = time.monotonic() + timeout
        for i, e in enumerate(self.events):
            if e["method"] == method:
                return self.events.pop(i)
        while True:
            m = self._read_message(deadline)
            if m.get("method") == method:
                return m
            if "method" in m:
                self.events.append(m)


# What the page holds once loaded and its videos have decoded their first frame (or failed).
SURVEY = r"""
(async () => {
  const vids = [...document.querySelectorAll('video')];
  await Promise.all(vids.map(v => new Promise(done => {
    if (v.readyState >= 2 || v.error) return done();
    v.addEventListener('loadeddata', done, {once: true});
    v.addEventListener('error', done, {once: true});
    for (const s of v.querySelectorAll('source')) s.addEventListener('error', done, {once: true});
    setTimeout(done, %d);
  })));
  const src = v => { const s = v.querySelector('source'); return (s || v).getAttribute('src'); };
  return {
    images: [...document.images].map(i => ({src: i.getAttribute('src'), complete: i.complete,
                                             width: i.naturalWidth, alt: i.getAttribute('alt')})),
    videos: vids.map(v => ({src: src(v), ready: v.readyState, width: v.videoWidth,
                            error: v.error ? v.error.code : 0})),
    links: [...document.querySelectorAll('a[href]')].map(a => a.getAttribute('href')),
    tables: document.querySelectorAll('table').length,
    scripts: document.scripts.length,
  };
})()
""" % int(PAGE_TIMEOUT * 1000 * 0.8)


def png_pixels(data):
    """The RGB(A) rows of an 8-bit PNG (what Page.captureScreenshot writes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            assert body[8] == 8 and body[9] in (2, 6), "only 8-bit RGB or RGBA"
            channels = 3 if body[9] == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


def blank_reason(png):
    """Why a screenshot is blank (one colour nearly everywhere, or few colours), or None."""
    width, height, channels, rows = png_pixels(png)
    counts = {}
    for row in rows:
        for x in range(0, width * channels, channels):
            px = row[x:x + 3]
            counts[px] = counts.get(px, 0) + 1
    total = sum(counts.values())
    top = max(counts.values())
    if len(counts) < 32:
        return "only %d colours" % len(counts)
    if top > 0.985 * total:
        return "%.1f %% of it is one colour" % (100.0 * top / total)
    return None


def local_target(root, page_dir, ref):
    """The file a relative reference names inside root, or why it does not."""
    parsed = urllib.parse.urlsplit(ref)
    if parsed.scheme or parsed.netloc or ref.startswith("/"):
        return None, "is not a relative link"
    path = urllib.parse.unquote(parsed.path)
    if not path:
        return None, "names no file"
    target = os.path.realpath(os.path.join(page_dir, path))
    if os.path.commonpath([target, root]) != root:
        return None, "leaves the report directory"
    if not os.path.isfile(target):
        return None, "names no file (%s)" % os.path.relpath(target, root)
    return target, None


def check_page(browser, root, page, shots):
    problems = []
    rel = os.path.relpath(page, root)
    target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.send("Target.attachToTarget",
                           {"targetId": target, "flatten": True})["sessionId"]
    browser.events.clear()
    for domain in ("Page", "Runtime", "Log", "Network"):
        browser.send(domain + ".enable", session=session)
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": 1280, "height": 860, "deviceScaleFactor": 1, "mobile": False},
                 session=session)
    browser.send("Page.navigate", {"url": "file://" + urllib.parse.quote(page)},
                 session=session)
    browser.wait_event("Page.loadEventFired")
    survey = browser.send("Runtime.evaluate", {"expression": SURVEY, "awaitPromise": True,
                                               "returnByValue": True}, session=session)
    if "exceptionDetails" in survey:
        problems.append("the survey script failed: %s" % survey["exceptionDetails"])
        survey = {"images": [], "videos": [], "links": []}
    else:
        survey = survey["result"]["value"]
    shot = base64.b64decode(browser.send("Page.captureScreenshot", {"format": "png"},
                                         session=session)["data"])
    # the kept screenshot is full size; the blank check decodes a quarter-size one (pure Python)
    small = base64.b64decode(browser.send(
        "Page.captureScreenshot",
        {"format": "png", "clip": {"x": 0, "y": 0, "width": 1280, "height": 860, "scale": 0.25}},
        session=session)["data"])
    shot_path = os.path.join(shots, rel.replace("/", "_")[:-len(".html")] + ".png")
    with open(shot_path, "wb") as f:
        f.write(shot)
    # drain what arrived meanwhile, then read the events of this page
    browser.send("Runtime.evaluate", {"expression": "1"}, session=session)
    for e in browser.events:
        m, p = e["method"], e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
            problems.append("console error: %s" % text)
        elif m == "Runtime.exceptionThrown":
            problems.append("uncaught exception: %s" % p["exceptionDetails"].get("text"))
        elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
            problems.append("console error: %s (%s)" % (p["entry"]["text"],
                                                         p["entry"].get("url", "")))
        elif m == "Network.loadingFailed" and not p.get("canceled"):
            problems.append("failed request: %s" % p.get("errorText"))
        elif m == "Network.requestWillBeSent":
            url = p["request"]["url"]
            if not url.startswith(("file:", "data:", "about:")):
                problems.append("a request off the local disk: %s" % url)
    browser.events.clear()
    browser.send("Target.closeTarget", {"targetId": target})
    page_dir = os.path.dirname(page)
    for img in survey["images"]:
        if not img["complete"] or img["width"] <= 0:
            problems.append("image %s did not load (naturalWidth %d)" % (img["src"], img["width"]))
        if not img["alt"]:
            problems.append("image %s has no alt text" % img["src"])
    for v in survey["videos"]:
        if v["error"] or v["ready"] < 2 or v["width"] <= 0:
            problems.append("video %s has no decoded first frame (readyState %d, width %d, "
                            "error %d)" % (v["src"], v["ready"], v["width"], v["error"]))
    refs = [("link", h) for h in survey["links"]] + \
           [("image", i["src"]) for i in survey["images"]] + \
           [("video", v["src"]) for v in survey["videos"]]
    for what, ref in refs:
        _, why = local_target(root, page_dir, ref or "")
        if why:
            problems.append("%s %s %s" % (what, ref, why))
    why = blank_reason(small)
    if why:
        problems.append("the screenshot %s is blank: %s" % (shot_path, why))
    return problems, survey


def main():
    if len(sys.argv) != 4:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    chromium, root, shots = sys.argv[1], os.path.realpath(sys.argv[2]), sys.argv[3]
    os.makedirs(shots, exist_ok=True)
    pages = sorted(os.path.join(d, f) for d, _, files in os.walk(root) for f in files
                   if f == "index.html")
    if not pages:
        print("FAIL: no index.html under %s" % root)
        return 1
    browser = Browser(chromium)
    failed = 0
    try:
        browser.send("Target.setDiscoverTargets", {"discover": False}, timeout=60)
        for page in pages:
            problems, survey = check_page(browser, root, page, shots)
            rel = os.path.relpath(page, root)
            if problems:
                failed += 1
                for p in problems:
                    print("FAIL: %s: %s" % (rel, p))
            else:
                print("ok: %s: %d images, %d videos, %d links, %d tables" % (
                    rel, len(survey["images"]), len(survey["videos"]), len(survey["links"]),
                    survey["tables"]))
    finally:
        browser.close()
    print("%d pages, %d failed" % (len(pages), failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
