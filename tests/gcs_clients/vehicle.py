"""A real vehicle for the ground-station clients: `auv-autopilot` and `auv-sim` as two processes in real time,
the autopilot's --gcs link pointed at a free UDP port where the client under test listens."""
from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "hil_sim" / "scenarios" / "paper.waypoints"
STARTUP_S = 20.0


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class Vehicle:
    """`with Vehicle(folder, gcs_port, autopilot_args) as v:` starts the autopilot (udpin on a port it picks,
    reported in its ready file) and then the simulator; `restart_autopilot()` stops (SIGTERM) and starts the
    autopilot again with the same arguments. Every process started is stopped by its pid on the way out."""

    def __init__(self, folder: Path, gcs_port: int, autopilot_args: tuple = (), sim_s: float = 120.0) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.gcs_port = gcs_port
        self.autopilot_args = tuple(autopilot_args)
        self.sim_s = sim_s
        self.autopilot: subprocess.Popen | None = None
        self.sim: subprocess.Popen | None = None
        self.starts = 0

    def _start(self, name: str, argv: list) -> subprocess.Popen:
        log = open(self.folder / f"{name}.log", "ab")
        proc = subprocess.Popen([sys.executable, "-m", *argv], stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        log.close()
        return proc

    def start_autopilot(self) -> int:
        """Start the autopilot; returns the UDP port of its HIL link."""
        self.starts += 1
        ready = self.folder / f"ready{self.starts}.json"
        self.autopilot = self._start("autopilot", [
            "autopilot.app.cli", "--link", "udpin:127.0.0.1:0", "--realtime", "--no-rt",
            "--gcs", f"udpout:127.0.0.1:{self.gcs_port}", "--ready-file", str(ready),
            "--out", str(self.folder / f"run{self.starts}"), *self.autopilot_args])
        deadline = time.monotonic() + STARTUP_S
        while not ready.exists():
            if self.autopilot.poll() is not None:
                raise RuntimeError(f"the autopilot exited with {self.autopilot.returncode}: "
                                   f"{(self.folder / 'autopilot.log').read_text()[-2000:]}")
            if time.monotonic() > deadline:
                raise RuntimeError("the autopilot wrote no ready file")
            time.sleep(0.05)
        return json.loads(ready.read_text())["local_address"][1]

    def __enter__(self) -> Vehicle:
        port = self.start_autopilot()
        self.sim = self._start("sim", ["hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--scenario", "paper",
                                       "--realtime", "--no-rt", "--duration-s", str(self.sim_s)])
        self.hil_port = port
        return self

    def stop_autopilot(self) -> int:
        """SIGTERM the autopilot and wait for it (it writes its files); returns its exit status."""
        proc, self.autopilot = self.autopilot, None
        proc.terminate()
        return proc.wait(timeout=20)

    def restart_autopilot(self) -> None:
        """Stop the autopilot (if it runs), start it again on a new HIL port and point a new simulator at it."""
        if self.autopilot is not None:
            self.stop_autopilot()
        if self.sim is not None and self.sim.poll() is None:
            self.sim.kill()
            self.sim.wait(timeout=10)
        port = self.start_autopilot()
        self.sim = self._start("sim", ["hil_sim.cli_sim", "--link", f"udpout:127.0.0.1:{port}", "--scenario", "paper",
                                       "--realtime", "--no-rt", "--duration-s", str(self.sim_s)])

    def stats(self) -> dict:
        """autopilot_stats.json of the last autopilot run (after stop_autopilot)."""
        return json.loads((self.folder / f"run{self.starts}" / "autopilot_stats.json").read_text())

    def __exit__(self, *exc) -> None:
        for proc in (self.sim, self.autopilot):
            if proc is not None and proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=10)
