#!/usr/bin/env python3
"""Browser test of web/dist in headless Chromium (WebGL2 through SwiftShader).

Serves web/dist on 127.0.0.1, opens it with ?autoplan&webgl&pace=0, and drives
Chromium over the DevTools protocol on a pipe (--remote-debugging-pipe, no
extra packages). Checks that:
  - the canvas shows the rendered scene (obstacle colours in a screenshot),
  - pressing Plan (?autoplan presses it on the first frame) ends in a
    collision-free plan, read from the page's #quadplan_status JSON,
  - the plan equals the native plan for the same seed to 1e-9 (when
    --native-json FILE holds `quadplan plan --json` output),
  - no panic or uncaught error reaches the console,
  - with --live-json, ?live-demo flies maps/live/map1-drag.toml live (the
    frames step it) and its flight is the native replay's (length to 1e-6 m,
    the same replans and moves),
  - with --site NAME, the embedded site map (?site=NAME, a terrain map such
    as hillside) plans collision-free and its shaded terrain is on the canvas.
Prints the .wasm size and the time to the first rendered frame.

  python3 tests/web_test.py [--dist web/dist] [--native-json plan.json] [--shot out.png]
"""

import argparse
import base64
import functools
import http.server
import json
import os
import shutil
import socketserver
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("no chromium found (apt-get install chromium)")


class Cdp:
    """Chrome DevTools protocol over --remote-debugging-pipe (fd 3 in, fd 4 out)."""

    def __init__(self, chromium, user_dir):
        to_chrome_r, self.to_chrome_w = os.pipe()
        self.from_chrome_r, from_chrome_w = os.pipe()
        args = [
            chromium,
            "--headless=new",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--remote-debugging-pipe",
            "--window-size=1280,800",
            "--no-first-run",
            "--no-default-browser-check",
            f"--user-data-dir={user_dir}",
            "about:blank",
        ]

        def wire():
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)

        self.proc = subprocess.Popen(
            args, pass_fds=(3, 4), preexec_fn=wire, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def _read_message(self, timeout):
        deadline = time.time() + timeout
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no message from chromium")
            import select

            r, _, _ = select.select([self.from_chrome_r], [], [], 0.5)
            if r:
                chunk = os.read(self.from_chrome_r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the pipe")
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_chrome_w, json.dumps(msg).encode() + b"\0")
        while True:
            m = self._read_message(timeout)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def pump(self, seconds):
        """Collects events for a while."""
        end = time.time() + seconds
        while time.time() < end:
            try:
                self.events.append(self._read_message(max(0.05, end - time.time())))
            except TimeoutError:
                break

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def decode_png(data):
    """RGB(A) 8-bit non-interlaced PNG -> (width, height, channels, bytes)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, (depth, ctype, interlace)
            ch = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = w * ch
    out = bytearray(h * stride)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - ch] if x >= ch else 0
            b = prev[x]
            c = prev[x - ch] if x >= ch else 0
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
        out[y * stride : (y + 1) * stride] = line
        prev = line
    return w, h, ch, bytes(out)


def count_pixels(png, pred, step=2):
    w, h, ch, px = decode_png(png)
    n = 0
    for y in range(0, h, step):
        for x in range(0, w, step):
            i = (y * w + x) * ch
            if pred(px[i], px[i + 1], px[i + 2]):
                n += 1
    return n


def serve(directory):
    class Quiet(http.server.SimpleHTTPRequestHandler):
        extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".wasm": "application/wasm"}

        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=directory)
    httpd = socketserver.TCPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd


def console_texts(events):
    out = []
    for e in events:
        if e.get("method") == "Runtime.consoleAPICalled":
            p = e["params"]
            out.append((p["type"], " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])))
        elif e.get("method") == "Runtime.exceptionThrown":
            d = e["params"]["exceptionDetails"]
            out.append(("exception", d.get("exception", {}).get("description", d.get("text", ""))))
    return out


def live_phase(cdp, session, status, page_url, args):
    """The shipped live flight flown live in the page (stepped from the
    frames, no threads): it must be the native replay's flight (its length
    to 1e-6 m, its replans and moves)."""
    with open(args.live_json) as f:
        native = json.load(f)
    t0 = time.time()
    cdp.send("Page.navigate", {"url": page_url + "?live-demo&webgl&speed=16"}, session=session)
    seen_live, final = False, None
    while time.time() - t0 < args.timeout:
        cdp.pump(0.5)
        s = status()
        if not s:
            continue
        seen_live |= s.get("live_t_s") is not None
        if seen_live and s.get("live_t_s") is None and s.get("flown"):
            final = s
            break
        if any(kind in ("error", "exception") for kind, _ in console_texts(cdp.events)):
            break
    if final is None:
        return [f"the live flight did not end within {args.timeout:.0f} s (seen live: {seen_live}); last status: {status()}"]
    print(f"live flight in the page: {final['replans']} replans, {final['live_moves']} moves, "
          f"flown {final['flight_path_m']:.6f} m (native {native['flight']['total_path_m']:.6f} m) "
          f"after {time.time() - t0:.1f} s")
    failures = []
    if final["live_moves"] != len(native["replan"]["moves"]):
        failures.append(f"the page made {final['live_moves']} moves, the scenario holds {len(native['replan']['moves'])}")
    if final["replans"] != len(native["replan"]["events"]):
        failures.append(f"the page replanned {final['replans']} times, natively {len(native['replan']['events'])}")
    # Not to the bit: wasm's libm (sin, exp, ...) differs from the native one
    # by ulps, as the plans' 1e-12 m shows; a flight carries that along.
    if final["flight_collided"] or abs(final["flight_path_m"] - native["flight"]["total_path_m"]) > 1e-6:
        failures.append("the live flight in the page differs from the native replay "
                        f"({final['flight_path_m']} m vs {native['flight']['total_path_m']} m, "
                        f"collided {final['flight_collided']})")
    return failures


def site_phase(cdp, session, status, page_url, args):
    """An embedded site map with terrain (?site=NAME): Plan ends
    collision-free on it, and the canvas shows the terrain shaded by height
    (its meadow greens) and the site's shapes (their terracotta)."""
    t0 = time.time()
    cdp.events.clear()
    cdp.send("Page.navigate", {"url": page_url + f"?site={args.site}&autoplan&webgl&pace=0"}, session=session)
    final = None
    while time.time() - t0 < args.timeout:
        cdp.pump(0.5)
        s = status()
        if s and s.get("collision_free") is not None and not s.get("planning") and s.get("flown"):
            final = s
            break
        if any(kind in ("error", "exception") for kind, _ in console_texts(cdp.events)):
            break
    cdp.pump(1.0)
    shot = base64.b64decode(cdp.send("Page.captureScreenshot", {"format": "png"}, session=session)["data"])
    if args.site_shot:
        with open(args.site_shot, "wb") as f:
            f.write(shot)
    failures = [f"site {args.site}: console {kind}: {text[:500]}"
                for kind, text in console_texts(cdp.events) if kind in ("error", "exception") or "panicked" in text]
    if final is None:
        return failures + [f"site {args.site}: no finished plan within {args.timeout:.0f} s; last status: {status()}"]
    print(f"site {args.site}: plan {final['algo']} length {final['length_m']:.3f} m, "
          f"clearance {final['min_clearance_m']:.3f} m, collision_free={final['collision_free']} "
          f"after {time.time() - t0:.1f} s")
    if final["collision_free"] is not True:
        failures.append(f"site {args.site}: the web plan is not collision-free")
    green = count_pixels(shot, lambda r, g, b: g > r + 8 and g > b + 20)
    reddish = count_pixels(shot, lambda r, g, b: r > 150 and g < 150 and b < 150 and r - g > 40)
    print(f"site {args.site} screenshot: {green} terrain-green and {reddish} shape-coloured samples")
    if green < 500:
        failures.append(f"site {args.site}: no shaded terrain on the canvas ({green} green samples)")
    if reddish < 50:
        failures.append(f"site {args.site}: no shapes on the canvas ({reddish} reddish samples)")
    return failures


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dist", default="web/dist")
    ap.add_argument("--native-json", help="output of `quadplan plan --map maps/map1.toml --seed 1 --json -` (the default planner, as the page's Plan)")
    ap.add_argument("--live-json", help="output of `quadplan fly --replan --scenario maps/live/map1-drag.toml --json -`: "
                    "then the page's ?live-demo (that scenario flown live, stepped from the frames) must fly the same flight")
    ap.add_argument("--shot", help="write the screenshot here")
    ap.add_argument("--site", help="then open this embedded site map (?site=NAME, e.g. hillside): "
                    "Plan must end collision-free and the canvas show its shaded terrain")
    ap.add_argument("--site-shot", help="write the site's screenshot here")
    ap.add_argument("--timeout", type=float, default=300)
    args = ap.parse_args()

    wasm = os.path.join(args.dist, "quadplan_bg.wasm")
    assert os.path.isfile(os.path.join(args.dist, "index.html")), "no index.html in dist"
    assert os.path.isfile(wasm), "no .wasm in dist"
    print(f"wasm size: {os.path.getsize(wasm) / 1024:.0f} KiB")

    httpd = serve(args.dist)
    url = f"http://127.0.0.1:{httpd.server_address[1]}/index.html?autoplan&webgl&pace=0"
    user_dir = tempfile.mkdtemp(prefix="quadplan-chromium-")
    cdp = Cdp(find_chromium(), user_dir)
    failures = []
    try:
        targets = cdp.send("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        session = cdp.send("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
        cdp.send("Runtime.enable", session=session)
        cdp.send("Page.enable", session=session)
        t0 = time.time()
        cdp.send("Page.navigate", {"url": url}, session=session)

        def status():
            r = cdp.send(
                "Runtime.evaluate",
                {"expression": "document.getElementById('quadplan_status').textContent", "returnByValue": True},
                session=session,
            )
            text = r.get("result", {}).get("value") or ""
            try:
                return json.loads(text) if text else None
            except json.JSONDecodeError:
                return None

        first_frame = None
        final = None
        while time.time() - t0 < args.timeout:
            cdp.pump(0.5)
            s = status()
            if s is not None and first_frame is None:
                first_frame = time.time() - t0
                print(f"time to first frame: {first_frame:.1f} s")
            if s and s.get("collision_free") is not None and not s.get("planning") and s.get("flown"):
                final = s
                break
            if any(kind in ("error", "exception") for kind, _ in console_texts(cdp.events)):
                break
        cdp.pump(1.0)
        shot = base64.b64decode(cdp.send("Page.captureScreenshot", {"format": "png"}, session=session)["data"])
        if args.shot:
            with open(args.shot, "wb") as f:
                f.write(shot)
        logs = console_texts(cdp.events)
        for kind, text in logs:
            if kind in ("error", "exception") or "panicked" in text:
                failures.append(f"console {kind}: {text[:500]}")
        if final is None:
            failures.append(f"no finished plan within {args.timeout:.0f} s; last status: {status()}")
        else:
            print(f"plan: {final['algo']} seed {final['seed']} length {final['length_m']:.3f} m, "
                  f"clearance {final['min_clearance_m']:.3f} m, collision_free={final['collision_free']} "
                  f"after {time.time() - t0:.1f} s")
            if final["collision_free"] is not True:
                failures.append("the web plan is not collision-free")
            if args.native_json:
                with open(args.native_json) as f:
                    native = json.load(f)
                if (final["algo"], final["seed"]) != (native["algo"], native["seed"]):
                    failures.append(
                        f"the web planned {final['algo']} seed {final['seed']}, the native file holds "
                        f"{native['algo']} seed {native['seed']}"
                    )
                worst = max(
                    abs(a - b)
                    for wa, wb in zip(final["waypoints_m"], native["waypoints"])
                    for a, b in zip(wa, wb)
                )
                print(f"largest waypoint difference web vs native: {worst:.3e} m")
                if worst > 1e-9:
                    failures.append(f"web and native plans differ by {worst} m")
        # The scene: obstacle red and the light 3D background both on screen.
        reddish = count_pixels(shot, lambda r, g, b: r > 150 and g < 150 and b < 150 and r - g > 40)
        light = count_pixels(shot, lambda r, g, b: r > 225 and g > 225 and b > 225)
        print(f"screenshot: {reddish} obstacle-coloured and {light} background samples")
        if reddish < 500:
            failures.append(f"no obstacles on the canvas ({reddish} reddish samples)")
        if light < 5000:
            failures.append(f"no 3D view background on the canvas ({light} light samples)")
        if args.live_json:
            failures += live_phase(cdp, session, status, url.split("?")[0], args)
        if args.site:
            failures += site_phase(cdp, session, status, url.split("?")[0], args)
    finally:
        cdp.close()
        httpd.shutdown()
        shutil.rmtree(user_dir, ignore_errors=True)
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("web test passed")


if __name__ == "__main__":
    main()
