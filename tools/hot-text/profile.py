#!/usr/bin/env python3
"""Writes the list of functions agent processes execute, for the linker to place together.

Builds the release executable, then runs each scenario given (by default a set of every law's
agents in both clocks, headed by the bench's stepped ring) with every agent as an external agent
of `flotilla launch`, each agent under Valgrind's callgrind and started as the launcher would
start it (the launcher's environment for children, its Unix-socket router,
`--exit-with-parent`), and lists the functions of the `flotilla` executable that any of them
executed. Then native passes: the executable is linked with the list, the scenarios (and the
large rings of NATIVE_ONLY) are launched natively under `perf record -e page-faults`, and each
pass moves to the end of the first scenario's block what the bench's rings faulted at outside
it and what any launched process (agents and supervisor) faulted at outside the list, until a
pass moves none or the passes are done. Last it links the release build with the final list.

build.rs gives the file to the linker (`--symbol-ordering-file`), which places those functions
first in `.text`: the pages an agent maps are then the pages it runs (tools/hot-text/README.md,
docs/PERFORMANCE.md "Processes and memory").

    python3 tools/hot-text/profile.py          # about 15 minutes

Needs valgrind and perf. The names are the mangled ones of this toolchain and this Cargo.lock:
after a toolchain or dependency update, run this again.
"""
import argparse, bisect, os, re, shutil, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ORDER = os.path.join(HERE, "agent-functions.txt")
# The default set, in order of precedence (below): the bench's stepped ring, then every law's
# agent in both clocks.
DEFAULT = [
    "tools/hot-text/bench-ring.toml",
    "scenarios/consensus-six.toml",
    "scenarios/consensus-ring-wall.toml",
    "scenarios/spacecraft-nine.toml",
    "scenarios/spacecraft-nine-wall.toml",
    "scenarios/uav-trail.toml",
    "scenarios/uav-trail-wall.toml",
    "scenarios/coordination-response.toml",
    "scenarios/satisficing-spiral-wall.toml",
    "scenarios/dynamic-consensus.toml",
    "scenarios/switching-five.toml",
]


# Launched natively only (too many processes for callgrind): the bench's rings of 100, stepped
# and wall (a unit test keeps both equal to the bench's own), and a 50-agent ring, for the code
# paths of large rings (sorting more than a few dozen neighbours or agents, say).
NATIVE_ONLY = [
    "tools/hot-text/bench-ring-100.toml",
    "tools/hot-text/bench-wall-100.toml",
    "scenarios/bench/ring-50.toml",
]


def child_environment():
    """What the launcher puts into its children's environment (`CHILD_ENVIRONMENT`), read from
    where it is defined."""
    src = open(os.path.join(ROOT, "crates/launch/src/children.rs")).read()
    constants = dict(re.findall(r'pub const ([A-Z_]+): &str = "([^"]+)";', src))
    table = re.search(r"pub const CHILD_ENVIRONMENT[^=]*= \[(.*?)\];", src, re.S).group(1)
    return {key: constants.get(value, value.strip('"'))
            for key, value in re.findall(r'\("([A-Z_]+)", ([A-Z_]+|"[^"]*")\)', table)}


def profile(flotilla, scenario, work):
    """Runs `scenario` with its agents under callgrind; returns their output files."""
    outs = []
    name = os.path.splitext(os.path.basename(scenario))[0]
    run = os.path.join(work, name)
    sock = os.path.join(work, name + ".sock")
    valid = subprocess.run([flotilla, "validate", scenario], capture_output=True, text=True, check=True)
    agents_in_run = int(re.search(r"valid \((\d+) agents\)", valid.stdout + valid.stderr).group(1))
    launcher = subprocess.Popen(
        [flotilla, "launch", scenario, "--listen", "unixsock-stream/" + sock, "--external",
         f"1-{agents_in_run}",
         "--out", run, "--progress", "none"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    commands = []
    for line in launcher.stdout:
        line = line.strip()
        if line.startswith("flotilla agent "):
            commands.append(line.split()[1:])
        elif line.startswith("(each host needs"):
            break
        elif line and not line.startswith("waiting"):
            print(f"  {name}: {line}", file=sys.stderr)
    env = dict(child_environment(), **os.environ)
    agents = []
    for args in commands:
        agent_id = args[args.index("--id") + 1]
        out = os.path.join(work, f"{name}-agent-{agent_id}.callgrind")
        outs.append(out)
        agents.append(subprocess.Popen(
            ["valgrind", "--tool=callgrind", "--demangle=no", "--callgrind-out-file=" + out,
             flotilla, *args, "--exit-with-parent"],
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
    tail = launcher.stdout.read()
    launcher.wait()
    for a in agents:
        a.stdin.close()
    for a in agents:
        a.wait()
    last = [l for l in tail.splitlines() if l.strip()][-3:]
    print(f"  {name}: {len(agents)} agents under callgrind, launcher exit {launcher.returncode}; "
          + " | ".join(l.strip() for l in last), file=sys.stderr)
    return outs


def executed(outs):
    names = set()
    for out in outs:
        if not os.path.exists(out):
            continue
        for line in open(out, errors="replace"):
            m = re.match(r"c?fn=\(\d+\) (.+)$", line.rstrip("\n"))
            if m:
                names.add(m.group(1).strip())
    return names


def release_build():
    """Builds (or links again) the release executable with the current list; returns its path."""
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    return os.path.join(ROOT, "target/release/flotilla")


def text_functions(flotilla):
    """The executable's functions: name -> (address, size)."""
    nm = subprocess.run(["nm", "-S", "--defined-only", flotilla], capture_output=True, text=True,
                        check=True).stdout
    functions = {}
    for line in nm.splitlines():
        f = line.split()
        if len(f) == 4 and f[2] in "tTW":
            functions.setdefault(f[3], (int(f[0], 16), int(f[1], 16)))
    return functions


def faulted(flotilla, scenario, work):
    """Functions of `flotilla` at which the children of a native launch of `scenario` took a
    page fault (`perf record -e page-faults`): code they ran that no fault before had mapped."""
    data = os.path.join(work, "faults.data")
    subprocess.run(["perf", "record", "-q", "-e", "page-faults", "-c", "1", "-d", "-o", data, "--",
                    flotilla, "launch", scenario, "--out", os.path.join(work, "native"),
                    "--progress", "none"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    script = subprocess.run(["perf", "script", "-i", data, "-F", "pid,ip,addr"],
                            capture_output=True, text=True).stdout
    shutil.rmtree(os.path.join(work, "native"), ignore_errors=True)
    launcher, addresses = None, set()
    for line in script.splitlines():
        f = line.split()
        if len(f) != 3:
            continue
        launcher = launcher or f[0]  # perf's own child, the launcher, faults first
        if f[0] != launcher and f[1] == f[2]:  # an instruction fetch of one of its children
            addresses.add(int(f[1], 16))
    return addresses


HEADER = ("# The functions agent processes run, placed first in `.text` by the linker (build.rs); "
          "made by tools/hot-text/profile.py, never edited by hand.")
MARKER = "# The first scenario's agents ran the functions above this line."


def write(front, rest, path):
    with open(path, "w") as f:
        f.write("".join(line + "\n" for line in [HEADER, *front, MARKER, *rest]))


def read(path):
    """The list's two parts: the functions above the marker and those below it."""
    lines = [line.strip() for line in open(path)]
    cut = lines.index(MARKER) if MARKER in lines else len(lines)
    names = lambda part: [line for line in part if line and not line.startswith("#")]
    return names(lines[:cut]), names(lines[cut:])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenarios", nargs="*", default=DEFAULT,
                   help="the first one's agents' functions go first (default: %(default)s)")
    p.add_argument("--out", default=ORDER)
    p.add_argument("--native-passes", type=int, default=4,
                   help="native launches under perf after the callgrind profile, each adding the "
                        "functions at which the children still faulted outside the list")
    p.add_argument("--native-scenarios", nargs="*", default=NATIVE_ONLY,
                   help="launched in the native passes only, besides the scenarios")
    p.add_argument("--native-only", action="store_true",
                   help="keep the list and only run the native passes")
    args = p.parse_args()
    for tool in ["valgrind", "perf"]:
        if not shutil.which(tool):
            sys.exit(f"{tool} is needed (apt-get install valgrind linux-perf)")
    scenarios = [s if os.path.isabs(s) else os.path.join(ROOT, s) for s in args.scenarios]
    native = [s if os.path.isabs(s) else os.path.join(ROOT, s) for s in args.native_scenarios]
    work = tempfile.mkdtemp(prefix="hot-text-")
    flotilla = release_build()
    if args.native_only:
        front, rest = read(args.out)
    else:
        runs_of = {}  # function name -> the scenarios whose agents executed it
        for s in scenarios:
            print(f"{os.path.relpath(s, ROOT)} under callgrind …", file=sys.stderr)
            for name in executed(profile(flotilla, s, work)):
                runs_of.setdefault(name, set()).add(s)
        functions = {n: at for n, at in text_functions(flotilla).items() if n in runs_of}

        # The first scenario's functions first, those of the second among them first and the
        # rest of its own right after, and so on (the order of the membership vectors): the
        # first scenario's agents run one contiguous block, each later one's few blocks, all
        # within the listed functions. Within a block the executable's address order, which
        # keeps a crate's code together.
        def key(name):
            return ([s not in runs_of[name] for s in scenarios], functions[name][0])

        ordered = sorted(functions, key=key)
        front = [n for n in ordered if scenarios[0] in runs_of[n]]
        rest = [n for n in ordered if scenarios[0] not in runs_of[n]]
        size = sum(functions[n][1] for n in ordered)
        print(f"callgrind: {len(ordered)} functions, {size / 2**20:.2f} MiB", file=sys.stderr)
    # Callgrind misses what runs only natively (the vDSO's set-up, which Valgrind does not
    # offer; paths that depend on timing or on the ring's size): native launches still fault
    # in the rest. Each pass moves to the end of the first block what the bench's rings (the
    # first scenario and the native-only ones) faulted at outside it, and what any scenario
    # faulted at outside the list.
    bench_rings = [scenarios[0], *native]
    for n in range(args.native_passes):
        write(front, rest, args.out)
        flotilla = release_build()
        functions = text_functions(flotilla)
        starts = sorted((at[0], name) for name, at in functions.items())
        in_front, listed, moved = set(front), set(front) | set(rest), []
        for s in scenarios + native:
            for a in sorted(faulted(flotilla, s, work)):
                i = bisect.bisect_right(starts, (a, "\uffff")) - 1
                if i < 0:
                    continue
                start, name = starts[i]
                outside = name not in in_front if s in bench_rings else name not in listed
                if a < start + functions[name][1] and outside:
                    in_front.add(name)
                    listed.add(name)
                    moved.append(name)
        front += moved
        rest = [name for name in rest if name not in in_front]
        print(f"native pass {n + 1}: {len(moved)} functions moved up", file=sys.stderr)
        if not moved:
            break
    write(front, rest, args.out)
    release_build()
    print(f"{len(front)} + {len(rest)} functions written to {os.path.relpath(args.out, ROOT)}; the "
          "release build is linked with them", file=sys.stderr)
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
