"""The peers on the same machine: SUMO (the `sumo` binary and libsumo, PyPI eclipse-sumo and
libsumo 1.28) and Autopysta (PyPI) on the paper's 95-car IDM platoon: the leader cruising at
38 km/h, IDM followers (a 0.6 m/s², b 2 m/s², s0 1.5 m, T 1.5 s, length 5 m, v0 120 km/h),
1500 s at 0.1 s steps. Rate = vehicle-updates (vehicles present × steps, counted) per second of
wall time, the median of --repeats runs.

Run in a venv of its own (these packages are benchmarks only, not test dependencies):

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install eclipse-sumo==1.28.0 \\
        libsumo==1.28.0 autopysta
    /tmp/peers/bin/python python/bench/peers.py --repeats 3 --cli target/release/platoon-lab
"""

import argparse
import json
import os
import statistics
import sys
import subprocess
import tempfile
import time

CARS, DURATION, DT, VL = 95, 1500.0, 0.1, 38 / 3.6
STEPS = round(DURATION / DT)


def median_rate(f, repeats):
    """Median rate of `repeats` calls of f, which returns the updates it did (timed here) or
    (updates, seconds) when it timed itself."""
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        updates, seconds = out if isinstance(out, tuple) else (out, time.perf_counter() - t0)
        rates.append(updates / seconds)
    return statistics.median(rates), updates


def sumo_files(d):
    """A 25 km one-lane road and the platoon standing at its start, 6.5 m apart (SUMO's IDM,
    the leader's maxSpeed 38 km/h)."""
    import sumo

    with open(f"{d}/road.nod.xml", "w") as f:
        f.write('<nodes><node id="a" x="0" y="0"/><node id="b" x="25000" y="0"/></nodes>\n')
    with open(f"{d}/road.edg.xml", "w") as f:
        f.write('<edges><edge id="road" from="a" to="b" numLanes="1" speed="40"/></edges>\n')
    subprocess.run([os.path.join(sumo.SUMO_HOME, "bin", "netconvert"), "-n", f"{d}/road.nod.xml",
                    "-e", f"{d}/road.edg.xml", "-o", f"{d}/road.net.xml"], check=True,
                   capture_output=True)
    idm = 'carFollowModel="IDM" accel="0.6" decel="2.0" minGap="1.5" tau="1.5" length="5"'
    lines = ['<routes>',
             f'<vType id="lead" {idm} maxSpeed="{VL}" speedDev="0"/>',
             f'<vType id="car" {idm} maxSpeed="33.333" speedDev="0"/>',
             '<route id="r" edges="road"/>']
    for k in range(CARS):
        lines.append(f'<vehicle id="c{k}" type="{"lead" if k == 0 else "car"}" route="r" '
                     f'depart="0" departPos="{1000 - 6.5 * k:.1f}" departSpeed="0"/>')
    lines.append('</routes>')
    with open(f"{d}/platoon.rou.xml", "w") as f:
        f.write("\n".join(lines) + "\n")
    return ["-n", f"{d}/road.net.xml", "-r", f"{d}/platoon.rou.xml", "--step-length", str(DT),
            "--end", str(DURATION), "--no-step-log", "--no-warnings", "--seed", "1"]


def sumo_binary(args):
    import sumo

    subprocess.run([os.path.join(sumo.SUMO_HOME, "bin", "sumo"), *args], check=True,
                   capture_output=True)
    return CARS * STEPS  # every car is inserted at t = 0 and stays on the 25 km road


def libsumo_run(args, read_speeds):
    import libsumo

    libsumo.start(["sumo", *args])
    updates = 0
    for _ in range(STEPS):
        libsumo.simulationStep()
        ids = libsumo.vehicle.getIDList()
        updates += len(ids)
        if read_speeds:  # what a std-of-speed curve needs: every car's speed at every step
            [libsumo.vehicle.getSpeed(v) for v in ids]
    libsumo.close()
    return updates


def autopysta_run():
    import autopysta as ap

    params = ap.p_idm(120 / 3.6, 1.5, 0.6, 2.0, 1.5, 5.0)
    model = ap.idm(params)
    # A leader on a given trajectory (accelerating at 0.6 m/s² to 38 km/h, then cruising) and
    # 94 IDM followers injected behind it at standstill spacing.
    x, v, xs = 1000.0, 0.0, []
    for _ in range(STEPS + 10):  # autopysta reads a few points past the end
        xs.append(x)
        v = min(v + 0.6 * DT, VL)
        x += v * DT
    # pybind11 keeps no references: every object the simulation points to stays named here
    # (a temporary Geometry or no_lch() is freed at once and the run segfaults).
    leader = ap.Vehicle(xs, 1)
    creator = ap.FixedStateCreator(model, 6.5, 0.0, CARS - 1)
    lcm, road = ap.no_lch(), ap.Geometry(25000.0, 1)
    sim = ap.Simulation(lcm, DURATION, road, [creator], [leader], DT)
    t0 = time.perf_counter()
    results = sim.run()
    seconds = time.perf_counter() - t0
    # Reading the results aborts with a double free in autopysta 0.0.40, so the updates are
    # counted as 95 cars x steps: an upper bound (the creator lets followers in one by one,
    # at most 94), which can only flatter autopysta's rate.
    del results
    return CARS * STEPS, seconds


def autopysta_in_child():
    """Autopysta aborts when its objects are freed at exit (rc 134 after the results are out),
    so each run is a child process; the child times its own run and prints it."""
    p = subprocess.run([sys.executable, __file__, "--autopysta-child"], capture_output=True,
                       text=True)
    lines = [line for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    if not lines:
        raise RuntimeError(f"autopysta child exited {p.returncode}: {p.stderr[-300:]}")
    _, updates, seconds = lines[-1].split()
    return int(updates), float(seconds)


def lab_run(cli):
    """The lab's figure on the same machine: `platoon-lab bench --models idm` (one core, the
    same 95-car 1500 s IDM platoon), its median run."""
    out = subprocess.run([cli, "bench", "--models", "idm", "--seconds", "3", "--json"],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out)["results"][0]
    return r["median_vehicle_updates_per_s"]


def main():
    ap_ = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap_.add_argument("--repeats", type=int, default=3)
    ap_.add_argument("--cli", default=os.environ.get("PLATOON_LAB_CLI", "target/release/platoon-lab"))
    ap_.add_argument("--autopysta-child", action="store_true", help=argparse.SUPPRESS)
    args = ap_.parse_args()
    if args.autopysta_child:
        updates, seconds = autopysta_run()
        print(f"RESULT {updates} {seconds}", flush=True)
        return
    rows = []
    with tempfile.TemporaryDirectory() as d:
        sargs = sumo_files(d)
        lab = statistics.median(lab_run(args.cli) for _ in range(args.repeats))
        rows.append(("platoon-lab (CLI bench, one core)", lab, CARS * STEPS))
        print(f"{rows[0][0]:<44} {lab / 1e6:8.2f} M vehicle-updates/s", flush=True)
        for name, f in [
            ("SUMO 1.28 sumo binary, no output", lambda: sumo_binary(sargs)),
            ("SUMO 1.28 libsumo, stepping only", lambda: libsumo_run(sargs, False)),
            ("SUMO 1.28 libsumo, + every speed", lambda: libsumo_run(sargs, True)),
            ("Autopysta 0.0.40 (idm, fixed-state creator)", autopysta_in_child),
        ]:
            try:
                rate, updates = median_rate(f, args.repeats)
                rows.append((name, rate, updates))
                print(f"{name:<44} {rate / 1e6:8.2f} M vehicle-updates/s ({updates} updates)",
                      flush=True)
            except Exception as e:  # a peer that cannot run here is reported, not hidden
                print(f"{name:<44} could not run: {type(e).__name__}: {e}", flush=True)
    for name, rate, _ in rows[1:]:
        print(f"platoon-lab is {lab / rate:7.1f}x {name}")


if __name__ == "__main__":
    main()
