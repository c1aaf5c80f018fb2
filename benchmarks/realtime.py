"""The purdue mode's real-time figures: the setpoints' lateness, and the virtual clock's speed.

Each row streams two motions at SPEED 20 (about 8 s) to ``puma-head rccl-emulator --realtime``
in a process of its own (the arm's controller is a machine of its own), under a load:

- quiet;
- busy: two other processes keep both cores busy;
- threads: four threads of the user's process spin in pure Python;
- both: the two busy processes and the four threads together.

``rccl.Link`` runs its channel as a thread of the user's process; ``rccl.ProcessLink`` runs
it in a process of its own at SCHED_FIFO. A setpoint is late when it goes more than a tenth
of a period after its time. Then the virtual clock: the same two motions on
``Link(ServoEmulator(clock="virtual"))``, quiet and with both cores busy, as simulated
seconds per wall second.

Run: python benchmarks/realtime.py [--quick] [--out FOLDER]  (writes FOLDER/realtime.md)
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import puma_head as ph
from puma_head import rccl

MOTIONS = (ph.JntAng(40, -50, 170, 20, -50, 60), ph.JntAng(10, -70, 190, 0, -30, 0))
SPEED = 20.0


def spin(stop: threading.Event) -> None:
    """A user's program that computes, in pure Python."""
    x = 0
    while not stop.is_set():
        x += 1


@contextmanager
def load(name: str) -> Iterator[None]:
    """The load of a row: busy processes, spinning threads of this process, both, or none."""
    procs = []
    if name in ("busy", "both"):
        procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    stop = threading.Event()
    threads = []
    if name in ("threads", "both"):
        threads = [threading.Thread(target=spin, args=(stop,)) for _ in range(4)]
    for t in threads:
        t.start()
    time.sleep(0.5)  # the load settles in
    try:
        yield
    finally:
        stop.set()
        for t in threads:
            t.join()
        for p in procs:
            p.kill()
            p.wait()


@contextmanager
def emulator(period: float) -> Iterator[str]:
    """``puma-head rccl-emulator --realtime`` in a process of its own, and its address."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "puma_head.cli", "rccl-emulator", "--port", "0", "--period",
         str(period), "--seconds", "900", "--realtime"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline()
    try:
        yield line.split(" on ")[1].split()[0]
    finally:
        proc.kill()
        proc.wait()


def two_motions(rig: ph.Rig) -> None:
    rig.speed = SPEED
    for q in MOTIONS:
        rig.move(q)


def lateness_row(period: float, load_name: str, channel: str) -> dict:
    with emulator(period) as address, load(load_name):
        kind = rccl.ProcessLink if channel == "process" else rccl.Link
        link = kind(address, period_s=period, timeout_s=max(1.0, 10 * period))
        error = ""
        try:
            rig = ph.Rig("puma761", controller=link)
            n0, sent0, late0 = link.stats.lateness_s.total, link.stats.sent, link.stats.late
            try:
                two_motions(rig)
            except ph.PumaHeadError as exc:  # a fault that lateness caused: the row says so
                error = f"{type(exc).__name__}: {exc}"
                print(f"  ({period * 1e3:g} ms, {load_name}, {channel}) {error}", file=sys.stderr)
            st = link.stats
            lat = np.array(st.lateness_s[n0 - st.lateness_s.total :], dtype=float)
            sent, late, missed = st.sent - sent0, st.late - late0, st.missed
        finally:
            link.close()
    return {"period": period, "load": load_name, "channel": channel, "sent": sent,
            "late": late, "missed": missed, "p50": float(np.percentile(lat, 50)),
            "p99": float(np.percentile(lat, 99)), "max": float(lat.max()),
            "error": error}  # fmt: skip


def virtual_speed(load_name: str) -> dict:
    with load(load_name):
        t = time.perf_counter()
        emu = rccl.ServoEmulator("puma761", clock="virtual")
        link = rccl.Link(emu)
        two_motions(ph.Rig("puma761", controller=link))
        wall = time.perf_counter() - t
        sim = link.time_s
        link.close()
    return {"load": load_name, "sim_s": sim, "wall_s": wall, "factor": sim / wall}


def fmt(s: float) -> str:
    return f"{s * 1e6:.1f} µs" if s < 1e-3 else f"{s * 1e3:.2f} ms"


GOALS = {
    (0.028, "both", "process"): ("none late", lambda r: r["late"] == 0 and not r["error"]),
    (0.004, "both", "process"): ("<= 0.1 % late", lambda r: r["late"] <= 0.001 * r["sent"]),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="28 ms only, quiet and both loads")
    ap.add_argument("--out", type=Path, default=Path("out/bench"))
    a = ap.parse_args()
    periods = (0.028,) if a.quick else (0.028, 0.004, 0.001)
    loads = ("quiet", "both") if a.quick else ("quiet", "busy", "threads", "both")
    lines = [
        "| period | load | channel | setpoints late | p50 / p99 / max lateness | missed "
        "| goal | met |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for period in periods:
        for load_name in loads:
            for channel in ("thread", "process"):
                r = lateness_row(period, load_name, channel)
                goal, ok = GOALS.get((period, load_name, channel), ("(reported)", None))
                met = "" if ok is None else ("yes" if ok(r) else "**no**")
                late = f"{r['late']} of {r['sent']} ({100 * r['late'] / max(r['sent'], 1):.2f} %)"
                if r["error"]:
                    late += f"; {r['error'][:60]}"
                line = (f"| {period * 1e3:g} ms | {load_name} | {channel} | {late} | "
                        f"{fmt(r['p50'])} / {fmt(r['p99'])} / {fmt(r['max'])} | {r['missed']} "
                        f"| {goal} | {met} |")  # fmt: skip
                print(line, flush=True)
                lines.append(line)
    lines += ["", "| virtual clock, load | simulated | wall | faster than real time | goal | met |",
              "|---|---|---|---|---|---|"]  # fmt: skip
    for load_name in ("quiet", "busy"):
        v = virtual_speed(load_name)
        ok = "" if load_name == "quiet" else ("yes" if v["factor"] >= 10 else "**no**")
        goal = "(reported)" if load_name == "quiet" else ">= 10x"
        line = (f"| {load_name} | {v['sim_s']:.2f} s | {v['wall_s']:.3f} s | {v['factor']:.1f}x "
                f"| {goal} | {ok} |")  # fmt: skip
        print(line, flush=True)
        lines.append(line)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "realtime.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {a.out / 'realtime.md'}")


if __name__ == "__main__":
    main()
