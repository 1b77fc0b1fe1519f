#!/usr/bin/python3
"""Loads MOTL's live view in a real browser and reports what the page drew.

Debian's chromium runs headless and is driven over the DevTools protocol on a pipe
(--remote-debugging-pipe: JSON messages ended by a NUL byte, commands on the browser's fd 3,
answers on its fd 4), so no other package is needed. The page keeps a hook, window.motlView
(daemon/web/view.html), that says how many frames it drew and which tracks it saw.

  browser_view.py URL SCREENSHOT.png [--frames N] [--tracks N] [--timeout S] [--scrub]

Waits until the page has drawn N frames and seen N distinct tracks (or the timeout), saves a
screenshot, prints one JSON object with the page's figures and the DOM's track rows, and exits 0
when both counts were reached, 1 when not, 2 when the browser could not be driven. --scrub
(`motl view`'s offline page): also moves the slider and checks the frame shown changed.
"""
import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, width=1280, height=800):
        # Debian's /usr/bin/chromium is a shell wrapper around this binary.
        binary = "/usr/lib/chromium/chromium"
        if not os.access(binary, os.X_OK):
            binary = shutil.which("chromium") or shutil.which("chromium-browser")
        if binary is None:
            raise RuntimeError("chromium is not installed (tools/setup-debian.sh installs it)")
        self.profile = tempfile.mkdtemp(prefix="motl-chromium-")
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def child_fds():
            # Through spare numbers first: a pipe may already be fd 3 or 4, and dup2 onto itself
            # would leave it close-on-exec.
            spare_r, spare_w = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(spare_r, 3)
            os.dup2(spare_w, 4)

        args = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--mute-audio",
                "--no-first-run", "--disable-extensions", "--disable-background-networking",
                "--user-data-dir=" + self.profile, "--window-size=%d,%d" % (width, height),
                "--remote-debugging-pipe", "about:blank"]
        # Python's own descriptors are close-on-exec (PEP 446); only the two dup2'ed ones pass.
        self.process = subprocess.Popen(args, close_fds=False, preexec_fn=child_fds,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._next_id = 0
        self._pending = b""
        self.session = None
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
        self.call("Page.enable")
        self.call("Runtime.enable")

    def _read_message(self, deadline):
        while b"\0" not in self._pending:
            if time.time() > deadline:
                raise RuntimeError("the browser did not answer")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("the browser exited")
            self._pending += chunk
        message, self._pending = self._pending.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, timeout=30, **params):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if self.session is not None and not method.startswith("Target."):
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            answer = self._read_message(deadline)
            if answer.get("id") == self._next_id:
                if "error" in answer:
                    raise RuntimeError("%s: %s" % (method, answer["error"]))
                return answer.get("result", {})

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError("page script failed: %s" % result["exceptionDetails"])
        return result["result"].get("value")

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png")["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


PAGE_STATE = """(() => {
  const v = window.motlView;
  if (!v) return null;
  return { frames: v.frames, tracks_seen: v.tracksSeen.size, max_tracks: v.maxTracks,
           track_rows: document.querySelectorAll('#tracks .track').length,
           learning_rows: document.querySelectorAll('#learning tr').length,
           connection: document.getElementById('conn').textContent,
           offline: v.offline, index: v.index, count: v.count,
           seq: v.frame ? v.frame.seq : null,
           points: v.frame ? v.frame.points_cm.length / 3 : 0,
           clusters: v.frame ? v.frame.clusters.length : 0,
           truth: v.frame && v.frame.truth ? v.frame.truth.length : null };
})()"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("screenshot")
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--tracks", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--scrub", action="store_true")
    args = parser.parse_args()
    try:
        browser = Browser()
    except Exception as e:
        print("browser_view: %s" % e, file=sys.stderr)
        return 2
    state = None
    try:
        browser.call("Page.navigate", url=args.url)
        deadline = time.time() + args.timeout
        while time.time() < deadline:
            state = browser.evaluate(PAGE_STATE)
            if state and state["frames"] >= args.frames and state["tracks_seen"] >= args.tracks:
                break
            if args.scrub and state and state["offline"] and state["count"] > 1 and state["frames"] >= 1:
                # Offline: play forward by moving the slider, as a user scrubbing would.
                browser.evaluate("(() => { const s = document.getElementById('scrub');"
                                 " s.value = Math.min(Number(s.max), Number(s.value) + 10);"
                                 " s.dispatchEvent(new Event('input')); })()")
            time.sleep(0.25)
        time.sleep(0.3)  # the last frame drawn before the picture
        state = browser.evaluate(PAGE_STATE)
        browser.screenshot(args.screenshot)
    except Exception as e:
        print("browser_view: %s" % e, file=sys.stderr)
        print(json.dumps(state))
        return 2
    finally:
        browser.close()
    print(json.dumps(state))
    ok = state is not None and state["frames"] >= args.frames and state["tracks_seen"] >= args.tracks
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
