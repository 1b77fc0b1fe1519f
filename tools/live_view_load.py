#!/usr/bin/python3
"""What live view viewers cost motld: its pipeline latencies and CPU with no viewer, one viewer
that never reads (a stalled browser), one that reads, and many that read.

For each scenario a fresh motld (build/daemon/motld) is fed the simulated atrium by
`motl sim --live` at real-time pace; the viewers connect to GET /live before the simulation
starts and stay to its end. Reported per scenario, from motld's own /status at the end: the
p50/p99 of its per-revolution 3D detection latency, its per-frame tracking latency (which
includes building the view frame), the revolution age (end of a revolution to its detections),
motld's CPU use (utime + stime over the run, from /proc) and the status server's frame counts.

  tools/live_view_load.py [--seconds 40] [--viewers 20] [--build build] [--scenarios none,stalled,one,many]
"""
import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks  # utime, stime


class Viewer(threading.Thread):
    """A /live client; reads everything unless stalled (then a tiny receive buffer, no reads)."""

    def __init__(self, port, stalled):
        super().__init__(daemon=True)
        self.sock = socket.socket()
        if stalled:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.sock.connect(("127.0.0.1", port))
        self.sock.sendall(b"GET /live HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        self.stalled = stalled
        self.events = 0
        self.running = True

    def run(self):
        if self.stalled:
            return
        tail = b""
        self.sock.settimeout(1.0)
        while self.running:
            try:
                data = self.sock.recv(1 << 20)
            except socket.timeout:
                continue
            except OSError:
                return
            if not data:
                return
            chunk = tail + data
            self.events += chunk.count(b"\ndata: {") + (1 if chunk.startswith(b"data: {") else 0)
            tail = chunk[-8:]

    def close(self):
        self.running = False
        try:
            self.sock.close()
        except OSError:
            pass


def run_scenario(build, seconds, stalled, readers):
    work = tempfile.mkdtemp(prefix="motl-live-load-")
    ready = os.path.join(work, "ready")
    motld = subprocess.Popen(
        [os.path.join(build, "daemon", "motld"), "--config", os.path.join(ROOT, "config", "motld.yaml"),
         "--set", "vlp16.bind_address=127.0.0.1", "--set", "vlp16.port=0", "--set", "status.port=0",
         "--set", "odometry.enabled=true", "--set", "odometry.port=0", "--set", "status.max_viewers=64",
         "--set", "status.max_connections=80", "--set", "detection.sensor_x_m=0.1",
         "--set", "detection.sensor_z_m=0.85", "--set", "state_dir=" + os.path.join(work, "state"),
         "--ready-file", ready], stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, "motld.err"), "w"))
    for _ in range(300):
        if os.path.exists(ready):
            break
        time.sleep(0.1)
    info = dict(line.strip().split("=", 1) for line in open(ready) if "=" in line)
    status_port = int(info["status_port"])
    viewers = [Viewer(status_port, True) for _ in range(stalled)] + [Viewer(status_port, False) for _ in range(readers)]
    for v in viewers:
        v.start()
    cpu_before, wall_before = cpu_seconds(motld.pid), time.time()
    subprocess.run([os.path.join(build, "tools", "motl"), "sim", "--scene",
                    os.path.join(ROOT, "config", "scenes", "atrium.yaml"), "--seed", "11", "--duration", str(seconds),
                    "--live", "127.0.0.1:" + info["vlp16_port"], "--position-port", info["vlp16_position_port"],
                    "--odom-port", info["odometry_port"]], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=True)
    cpu_after, wall_after = cpu_seconds(motld.pid), time.time()
    status = json.load(urllib.request.urlopen("http://127.0.0.1:%d/status" % status_port))
    for v in viewers:
        v.close()
    motld.terminate()
    motld.wait(timeout=30)
    p = status["perception"]
    return {
        "detection_p50_ms": p["detection"]["latency"]["p50_ms"],
        "detection_p99_ms": p["detection"]["latency"]["p99_ms"],
        "tracking_p50_ms": p["tracking"]["latency"]["p50_ms"],
        "tracking_p99_ms": p["tracking"]["latency"]["p99_ms"],
        "revolution_age_p99_ms": p["detection"]["revolution_age"]["p99_ms"],
        "revolutions_dropped": p["detection"]["revolutions_dropped"],
        "cpu_percent": 100.0 * (cpu_after - cpu_before) / (wall_after - wall_before),
        "server": status["status_server"],
        "events_per_reader": (sum(v.events for v in viewers if not v.stalled) / readers) if readers else 0,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=int, default=40)
    parser.add_argument("--viewers", type=int, default=20)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--scenarios", default="none,stalled,one,many")
    args = parser.parse_args()
    scenarios = {"none": (0, 0), "stalled": (1, 0), "one": (0, 1), "many": (0, args.viewers)}
    rows = []
    for name in args.scenarios.split(","):
        stalled, readers = scenarios[name]
        print("live_view_load: %s (%d stalled, %d reading viewers), %d s ..." % (name, stalled, readers, args.seconds),
              file=sys.stderr, flush=True)
        r = run_scenario(args.build, args.seconds, stalled, readers)
        rows.append((name, stalled, readers, r))
    print("| viewers | detection p50 / p99 ms | tracking p50 / p99 ms | revolution age p99 ms | motld CPU % "
          "| frames sent / dropped / cut | frames per reading viewer |")
    print("|---|---|---|---|---|---|---|")
    for name, stalled, readers, r in rows:
        label = {"none": "none", "stalled": "1 stalled (never reads)", "one": "1 reading",
                 "many": "%d reading" % readers}[name]
        s = r["server"]
        print("| %s | %.2f / %.2f | %.2f / %.2f | %.1f | %.1f | %d / %d / %d | %.0f |" % (
            label, r["detection_p50_ms"], r["detection_p99_ms"], r["tracking_p50_ms"], r["tracking_p99_ms"],
            r["revolution_age_p99_ms"], r["cpu_percent"], s["view_frames_sent"], s["view_frames_dropped"],
            s["viewers_cut"], r["events_per_reader"]))


if __name__ == "__main__":
    main()
