#!/usr/bin/env python3
"""Laws in Python beside Rust laws (docs/PERFORMANCE.md, "Laws in Python").

Launches scenarios/bench/ring-50.toml (stepped, 50 agent processes, the Rust law (3.3)) and the
same ring with the law written in Python (scenarios/python/consensus.py), and the Rust ring once
more from flotilla-python (libpython linked, no interpreter started); prints ticks per second
(summary.json), Pss and private memory per agent process (/proc/PID/smaps_rollup, sampled
halfway), and the cost of one update from `flotilla simulate` of both rings.

    python3 tools/bench-python/measure.py [TARGET_DIR]   # default target/debug
"""

import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "debug")
FLOTILLA = os.path.join(TARGET, "flotilla")
FLOTILLA_PYTHON = os.path.join(TARGET, "flotilla-python")


def python_ring(folder):
    """ring-50.toml with its [consensus] section replaced by the same law in Python."""
    text = open(os.path.join(ROOT, "scenarios", "bench", "ring-50.toml")).read()
    law = os.path.join(ROOT, "scenarios", "python", "consensus.py")
    text = re.sub(
        r'\[consensus\]\nscheme = "continuous"\ngamma = 1.0\n',
        '[python]\nmodule = "%s"\nclass = "Consensus"\n' % law,
        text,
    )
    text = text.replace('name = "ring-50"', 'name = "ring-50-python"')
    path = os.path.join(folder, "ring-50-python.toml")
    open(path, "w").write(text)
    return path


def rollup(pid):
    """(Pss, Private) of a process in KiB."""
    fields = {}
    with open("/proc/%d/smaps_rollup" % pid) as f:
        for line in f:
            parts = line.split()
            if len(parts) >= 2 and parts[0].endswith(":"):
                fields[parts[0][:-1]] = int(parts[1])
    return fields["Pss"], fields["Private_Clean"] + fields["Private_Dirty"]


def launch(executable, scenario, out):
    """Launches, samples the agents' memory when half the ticks are done; (ticks/s, Pss, private)."""
    child = subprocess.Popen(
        [executable, "launch", scenario, "--out", out, "--progress", "lines"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    memory = None
    for line in child.stderr:
        if memory is None and re.search(r"\((4\d|5\d|6\d) %\)", line):
            pids = [c["pid"] for c in json.load(open(os.path.join(out, "logs", "pids.json")))["children"]
                    if c["name"].startswith("agent-")]
            samples = [rollup(p) for p in pids]
            memory = (sum(s[0] for s in samples) / len(samples), sum(s[1] for s in samples) / len(samples))
    child.wait()
    summary = json.load(open(os.path.join(out, "summary.json")))
    return summary["timing"]["ticks_per_second"], memory


def simulate(scenario, out):
    started = time.monotonic()
    subprocess.run([FLOTILLA, "simulate", scenario, "--out", out], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - started


def main():
    with tempfile.TemporaryDirectory() as folder:
        rust = os.path.join(ROOT, "scenarios", "bench", "ring-50.toml")
        python = python_ring(folder)
        rows = [
            ("Rust law, flotilla", FLOTILLA, rust),
            ("Rust law, flotilla-python", FLOTILLA_PYTHON, rust),
            ("Python law", FLOTILLA, python),
        ]
        for i, (label, exe, scenario) in enumerate(rows):
            rate, memory = launch(exe, scenario, os.path.join(folder, "run%d" % i))
            pss, private = memory or (float("nan"), float("nan"))
            print("%-28s %8.1f ticks/s   Pss %7.0f KiB   private %7.0f KiB per agent" % (label, rate, pss, private))
        updates = 50 * 2000
        rust_s = simulate(rust, os.path.join(folder, "sim-rust"))
        python_s = simulate(python, os.path.join(folder, "sim-python"))
        print("simulate: Rust %.2f s, Python %.2f s for %d updates: %.1f µs more per Python update"
              % (rust_s, python_s, updates, (python_s - rust_s) / updates * 1e6))


if __name__ == "__main__":
    main()
