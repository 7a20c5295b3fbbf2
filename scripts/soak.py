#!/usr/bin/env python3
"""Chaos soak (scripts/soak.sh is the entry point; see its --help).

Two sessions on one scene (default scenes/aircraft_trap.json): a realtime one (100 Hz) and a
lockstep one (paced by a probe agent so its trajectory stays small). At random moments drawn
from --seed it SIGKILLs, SIGSTOPs and SIGCONTs random agents, restarts killed ones by hand,
swaps agents (to their own binary: must succeed; to /bin/false: must fail and keep the old
process), sends valid and hostile rate / delta / target / waypoint commands through bbctl,
connects viewer clients (HTTP, WebSocket readers, stuck readers, command senders) that vanish,
and kills the lockstep server once, restarting it with --resume.

Invariants, checked all along (each violation is named in the summary; exit 1):
  finite        every number in every trajectory line and in `bbctl status --json` is finite
  ticks         each trajectory's ticks are consecutive: none lost, none doubled (lockstep is
                the record; realtime is checked as well), across the resume too
  posting       every slot `working` in the registry whose process runs (not stopped by us, not
                in state T) has posted (its activation count moved) within the last second
  deaths        no agent exits unless the soak killed it (a control value never kills one)
  commands      valid commands are accepted (exit 0), hostile ones refused (non-zero exit)
  swap          a swap to the agent's own binary succeeds; to /bin/false it fails
  server-death  after the server's SIGKILL every agent of the session exits (promised: within a
                second; violation beyond --exit-limit seconds, default 3, for a loaded machine)
  resume        the resumed server reports "resumed at tick N" and ticks on from N
  shm           after the final stop nothing of either session is left in /dev/shm
  rss           memory stays flat: for every server, agent and viewer process that lived through
                at least half the run (and 20 s), the median RSS of its last quarter of samples
                exceeds that of its first quarter (after a 10 % warm-up) by at most
                --rss-tolerance percent plus 4 MiB (default 10 %)
  viewer        the viewers survive their clients
"""

import argparse
import base64
import ctypes
import json
import math
import os
import random
import signal
import socket
import statistics
import struct
import subprocess
import sys
import time

PR_SET_CHILD_SUBREAPER = 36


class Stop(Exception):
    """Raised by the signal handler: clean up and exit."""


def proc_state(pid):
    """Process state letter from /proc (R, S, T, Z, ...), None when gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return None


def alive(pid):
    s = proc_state(pid)
    return s is not None and s not in ("Z", "X")


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def children_of(pid):
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid:
            out.append(int(d))
    return out


def numbers_finite(v):
    """True when every number in a JSON value is finite (nlohmann writes NaN/inf as null)."""
    if isinstance(v, bool) or v is None:
        return True
    if isinstance(v, (int, float)):
        return math.isfinite(v)
    if isinstance(v, list):
        return all(numbers_finite(x) for x in v)
    if isinstance(v, dict):
        return all(numbers_finite(x) for x in v.values())
    return True


# Keys of a trajectory line that are always numbers (a null there is a NaN or an infinity).
TRAJ_NUMERIC = ("tick", "x", "y", "theta", "z", "alpha", "beta", "theta_b", "eps", "delta_pos",
                "delta_or")


class Session:
    def __init__(self, soak, mode):
        self.soak = soak
        self.mode = mode
        self.name = f"soak{os.getpid()}{'rt' if mode == 'realtime' else 'ls'}"
        d = soak.out
        self.traj = os.path.join(d, f"{self.name}.trajectory.jsonl")
        self.report = os.path.join(d, f"{self.name}.report.json")
        self.server = None
        self.server_starts = 0
        self.viewer = None
        self.viewer_port = None
        self.hand = {}  # pid -> Popen of agents restarted by hand
        self.stopped = set()  # pids we SIGSTOPped and not yet SIGCONTed
        self.killed = set()  # pids we SIGKILLed (or whose server we killed)
        self.busy = set()  # slots with an action in flight (restart, swap)
        self.traj_off = 0
        self.traj_buf = b""
        self.last_tick = None
        self.lines = 0
        self.seen = {}  # slot -> (pid, activations, time the count last moved)
        self.max_gap = 0.0
        self.max_gap_agent = "-"  # whose slot the longest gap was seen on
        self.registry = []
        self.down = False  # server killed, not yet resumed
        self.stats = dict(kills=0, stops=0, restarts=0, swaps_ok=0, swaps_refused=0, valid=0,
                          hostile=0, clients=0, status_checks=0, registry_checks=0)

    def note_gap(self, gap, name):
        if gap > self.max_gap:
            self.max_gap, self.max_gap_agent = gap, name

    # --- processes -------------------------------------------------------------------------
    def start_server(self, resume=False):
        s = self.soak
        args = [s.bin("blackboard_server"), "--scene", s.scene, "--session", self.name,
                "--agents", s.agent_set(self.mode), "--mode", self.mode, "--max-ticks", "0",
                "--solve", "none", "--trajectory", self.traj, "--report", self.report]
        if self.mode == "realtime":
            args += ["--hz", f"{s.a.hz:g}"]
        else:
            # A stopped agent costs each of its due ticks this long (not the 2 s default), so
            # the other agents' posts stay within the promised second.
            args += ["--deadline-ms", "150"]
        if resume:
            args.append("--resume")
        self.server_starts += 1
        log = open(os.path.join(s.out, f"{self.name}.server{self.server_starts}.log"), "wb")
        self.server = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL)
        log.close()
        self.down = False
        self.seen.clear()

    def server_log(self):
        with open(os.path.join(self.soak.out, f"{self.name}.server{self.server_starts}.log"),
                  errors="replace") as f:
            return f.read()

    def start_viewer(self):
        s = self.soak
        log = open(os.path.join(s.out, f"{self.name}.viewer.err"), "wb")
        self.viewer = subprocess.Popen(
            [s.bin("mkp_viewer"), "--session", self.name, "--port", "0", "--quiet", "--hz", "20",
             "--slow-client-ms", "1000"],
            stdout=subprocess.PIPE, stderr=log, stdin=subprocess.DEVNULL)
        log.close()
        line = self.viewer.stdout.readline().decode(errors="replace")
        # "mkp_viewer: session 'x' on http://127.0.0.1:PORT/"
        try:
            self.viewer_port = int(line.rsplit(":", 1)[1].strip().strip("/"))
        except (IndexError, ValueError):
            raise RuntimeError(f"viewer for {self.name} did not print its port: {line!r}")

    def bbctl(self, *args, timeout=None):
        try:
            r = subprocess.run([self.soak.bin("bbctl"), "--session", self.name, *args],
                               capture_output=True, text=True, timeout=timeout or 20,
                               stdin=subprocess.DEVNULL)
            return r.returncode, (r.stdout + r.stderr).strip()
        except subprocess.TimeoutExpired:
            return None, "bbctl timed out"

    def read_registry(self):
        code, out = self.bbctl("agents", "--json", timeout=10)
        if code != 0:
            return None
        try:
            self.registry = json.loads(out)
        except ValueError:
            return None
        return self.registry

    def slots(self, chaos=True):
        """Slots the chaos may act on (the lockstep pacer is the soak's metronome, not a subject)."""
        return [a for a in self.registry
                if not (chaos and a["name"] == "pacer") and a["name"] not in self.busy]

    def reap(self):
        for pid, p in list(self.hand.items()):
            if p.poll() is not None:
                del self.hand[pid]


class Soak:
    def __init__(self, a):
        self.a = a
        self.rng = random.Random(a.seed)
        self.out = a.out
        self.scene = a.scene
        self.violations = []
        self.viol_count = {}
        self.rss = {}  # (session, role, pid) -> [(t, kib)]
        self.pending = []  # (time, callable)
        self.clients = []  # (deadline, socket)
        self.exit_times = []
        self.swap_pids = set()  # bbctl swap processes in flight (ours to reap, not reap_orphans')
        self.resumed_at = None
        self.t0 = time.monotonic()
        self.sessions = [Session(self, "realtime"), Session(self, "lockstep")]

    def bin(self, name):
        return os.path.join(self.a.bin, name)

    def agent_set(self, mode):
        path = os.path.join(self.out, f"agents.{mode}.json")
        if not os.path.exists(path):
            with open(os.path.join(self.a.bin, "default_set.json")) as f:
                doc = json.load(f)
            if mode == "lockstep":
                doc["agents"].append({"name": "pacer", "binary": "probe_agent", "rate": 1,
                                      "paused": False,
                                      "args": ["--sleep-us", str(self.a.pace_us)]})
            with open(path, "w") as f:
                json.dump(doc, f, indent=2)
        return path

    def now(self):
        return time.monotonic() - self.t0

    def violate(self, name, text):
        self.viol_count[name] = self.viol_count.get(name, 0) + 1
        if self.viol_count[name] <= 5:
            msg = f"[{self.now():7.1f} s] {name}: {text}"
            self.violations.append(msg)
            print(f"soak: VIOLATION {msg}", file=sys.stderr, flush=True)

    def log(self, text):
        if self.a.verbose:
            print(f"soak: [{self.now():7.1f} s] {text}", flush=True)

    def later(self, delay, fn):
        self.pending.append((time.monotonic() + delay, fn))

    # --- invariants ---------------------------------------------------------------------------
    def check_trajectory(self, s):
        try:
            with open(s.traj, "rb") as f:
                f.seek(s.traj_off)
                data = f.read()
        except FileNotFoundError:
            return
        s.traj_off += len(data)
        buf = s.traj_buf + data
        *complete, s.traj_buf = buf.split(b"\n")  # a line still being written waits
        for raw in complete:
            if not raw:
                continue
            s.lines += 1
            try:
                line = json.loads(raw)
            except ValueError:
                self.violate("finite", f"{s.name}: trajectory line {s.lines} is not JSON: "
                             f"{raw[:120]!r}")
                continue
            bad = [k for k in TRAJ_NUMERIC if k in line and not isinstance(line[k], (int, float))]
            if bad or not numbers_finite(line):
                self.violate("finite", f"{s.name}: tick {line.get('tick')}: non-finite "
                             f"{bad or 'value'} in {raw[:200]!r}")
            tick = line.get("tick")
            if isinstance(tick, int):
                if s.last_tick is not None and tick != s.last_tick + 1:
                    kind = "doubled" if tick <= s.last_tick else "lost"
                    self.violate("ticks", f"{s.name} ({s.mode}): tick {tick} after "
                                 f"{s.last_tick} ({kind})")
                s.last_tick = tick

    def check_status(self, s):
        code, out = s.bbctl("status", "--json", timeout=10)
        if code != 0:
            return
        s.stats["status_checks"] += 1
        try:
            j = json.loads(out)
        except ValueError:
            self.violate("finite", f"{s.name}: bbctl status --json is not JSON: {out[:200]!r}")
            return
        keys = ("tick", "trunk", "head_deg", "cone_deg", "target", "waypoints", "delta_pos",
                "delta_or_deg")
        for k in keys:
            if k in j and (j[k] is None or not numbers_finite(j[k]) or
                           (isinstance(j[k], dict) and None in j[k].values())):
                self.violate("finite", f"{s.name}: status {k} = {j[k]}")

    def check_registry(self, s):
        reg = s.read_registry()
        if reg is None:
            return
        s.stats["registry_checks"] += 1
        t = time.monotonic()
        for a in reg:
            name, pid, state = a["name"], a["pid"], a["state"]
            st = proc_state(pid) if pid > 0 else None
            if state == "dead" and pid not in s.killed and pid > 0 and name not in s.busy:
                self.violate("deaths", f"{s.name}: agent '{name}' (pid {pid}) died on its own")
                s.killed.add(pid)  # reported once
            running = (state == "working" and pid > 0 and st not in (None, "Z", "X", "T", "t")
                       and pid not in s.stopped)
            if not running:
                s.seen.pop(name, None)
                continue
            prev = s.seen.get(name)
            if prev is None or prev[0] != pid:
                s.seen[name] = (pid, a["activations"], t)  # newly running: the second starts now
                continue
            gap = t - prev[2]  # since the count was last seen to move (sampled every 0.25 s)
            if prev[1] != a["activations"]:
                s.note_gap(gap, name)
                s.seen[name] = (pid, a["activations"], t)
                continue
            if gap > 1.0:
                s.note_gap(gap, name)
                self.violate("posting", f"{s.name}: '{name}' (pid {pid}) has not posted for "
                             f"{gap:.2f} s")
                s.seen[name] = (pid, a["activations"], t)  # one report per second of silence

    def sample_rss(self):
        t = self.now()
        for s in self.sessions:
            procs = []
            if s.server and s.server.poll() is None:
                procs.append(("server", s.server.pid))
            if s.viewer and s.viewer.poll() is None:
                procs.append(("viewer", s.viewer.pid))
            for a in s.registry:
                if a["pid"] > 0 and a["state"] in ("working", "paused"):
                    procs.append((a["name"], a["pid"]))
            for role, pid in procs:
                kib = rss_kib(pid)
                if kib:
                    self.rss.setdefault((s.name, role, pid), []).append((t, kib))

    def check_shm_left(self):
        try:
            names = os.listdir("/dev/shm")
        except OSError:
            return []
        return [n for n in names for s in self.sessions if n.startswith(f"mkp.{s.name}.")]

    # --- chaos --------------------------------------------------------------------------------
    def pick_session(self):
        live = [s for s in self.sessions if not s.down and s.registry]
        return self.rng.choice(live) if live else None

    def act(self):
        s = self.pick_session()
        if s is None:
            return
        r = self.rng.random()
        slots = s.slots()
        if r < 0.14 and slots:
            self.kill_agent(s, self.rng.choice(slots))
        elif r < 0.26 and slots:
            self.stop_agent(s, self.rng.choice(slots))
        elif r < 0.34 and slots:
            self.pause_agent(s, self.rng.choice(slots))
        elif r < 0.40 and slots:
            self.swap(s, self.rng.choice(slots))
        elif r < 0.78:
            self.command(s)
        else:
            self.viewer_client(s)

    def kill_agent(self, s, a):
        pid = a["pid"]
        if pid <= 0 or not alive(pid):
            return
        s.killed.add(pid)
        os.kill(pid, signal.SIGKILL)
        s.stopped.discard(pid)
        s.stats["kills"] += 1
        s.busy.add(a["name"])
        self.log(f"{s.name}: SIGKILL {a['name']} ({pid})")
        binary = a["binary"] if os.path.isabs(a["binary"]) else self.bin(a["binary"])
        self.later(self.rng.uniform(0.2, 2.0), lambda: self.restart(s, a["name"], binary))

    def restart(self, s, name, binary):
        s.busy.discard(name)
        if s.down:
            return  # the resumed server spawns its set again
        log = open(os.path.join(self.out, f"{s.name}.{name}.hand.log"), "ab")
        p = subprocess.Popen([binary, "--session", s.name, "--slot", name], stdout=log,
                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        s.hand[p.pid] = p
        s.stats["restarts"] += 1
        self.log(f"{s.name}: restarted {name} by hand ({p.pid})")

    def stop_agent(self, s, a):
        pid = a["pid"]
        if pid <= 0 or not alive(pid) or pid in s.stopped:
            return
        os.kill(pid, signal.SIGSTOP)
        s.stopped.add(pid)
        s.stats["stops"] += 1
        self.log(f"{s.name}: SIGSTOP {a['name']} ({pid})")

        def cont():
            if pid in s.stopped:
                s.stopped.discard(pid)
                if alive(pid):
                    os.kill(pid, signal.SIGCONT)
                # the registry's count may only move from now on
                s.seen.pop(a["name"], None)
        self.later(self.rng.uniform(0.1, 3.0), cont)

    def expect(self, s, args, ok, what):
        code, out = s.bbctl(*args)
        if code is None:
            self.violate("commands", f"{s.name}: bbctl {' '.join(args)}: no answer")
        elif (code == 0) != ok:
            if not ok and code == 0:
                self.violate("commands", f"{s.name}: hostile {what} accepted: bbctl "
                             f"{' '.join(args)} -> {out}")
            elif s.down:
                pass  # the server went away under it
            else:
                self.violate("commands", f"{s.name}: valid {what} refused: bbctl "
                             f"{' '.join(args)} -> exit {code}: {out}")
        s.stats["valid" if ok else "hostile"] += 1
        return code

    def pause_agent(self, s, a):
        name = a["name"]
        self.expect(s, ["pause", name], True, "pause")
        s.busy.add(name)
        server = s.server_starts

        def resume():
            s.busy.discard(name)
            if not s.down and s.server_starts == server:  # a resumed server starts unpaused
                self.expect(s, ["resume", name], True, "resume")
                s.seen.pop(name, None)
        self.later(self.rng.uniform(0.2, 3.0), resume)

    def swap(self, s, a):
        name, pid = a["name"], a["pid"]
        if a["state"] != "working" or pid in s.stopped:
            return
        hostile = self.rng.random() < 0.35
        binary = "/bin/false" if hostile else (
            a["binary"] if os.path.isabs(a["binary"]) else self.bin(a["binary"]))
        s.busy.add(name)
        log = open(os.path.join(self.out, f"{s.name}.swap.log"), "ab")
        p = subprocess.Popen([self.bin("bbctl"), "--session", s.name, "swap", name, binary],
                             stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        self.swap_pids.add(p.pid)
        self.log(f"{s.name}: swap {name} -> {binary}")
        started = time.monotonic()
        server = s.server_starts

        def check():
            code = p.poll()
            if code is not None:
                self.swap_pids.discard(p.pid)
            if code is None:
                if time.monotonic() - started < 60:
                    self.later(0.2, check)
                    return
                p.kill()
                p.wait()
                self.violate("swap", f"{s.name}: bbctl swap {name} {binary} did not answer in 60 s")
            elif hostile:
                if code == 0:
                    self.violate("swap", f"{s.name}: swap of {name} to /bin/false succeeded")
                else:
                    s.stats["swaps_refused"] += 1
            elif code == 0:
                s.stats["swaps_ok"] += 1
                s.killed.add(pid)  # the old process leaves the slot
            elif not s.down and s.server_starts == server:  # not cut short by the server kill
                self.violate("swap", f"{s.name}: swap of {name} to its own binary failed "
                             f"(exit {code}; see {s.name}.swap.log)")
            s.busy.discard(name)
            s.seen.pop(name, None)
        self.later(0.2, check)

    def command(self, s):
        rng = self.rng
        names = [a["name"] for a in s.registry] or ["attraction"]
        valid = rng.random() < 0.55
        k = rng.choice(["rate", "delta", "target", "waypoint"])
        if valid:
            if k == "rate":
                args = ["rate", rng.choice(names), str(rng.randint(1, 5))]
            elif k == "delta":
                args = rng.choice([["delta", "pos", f"{rng.uniform(0.004, 0.02):.4f}"],
                                   ["delta", "or", f"{rng.uniform(0.2, 1.0):.3f}"]])
            elif k == "target":
                args = ["target", f"{rng.uniform(-1.5, 1.5):.3f}", f"{rng.uniform(-1.5, 1.5):.3f}",
                        f"{rng.uniform(0.5, 2.2):.3f}"]
            else:
                args = (["waypoint", "clear"] if rng.random() < 0.4 else
                        ["waypoint", "add", f"{rng.uniform(-2, 2):.3f}",
                         f"{rng.uniform(-2, 2):.3f}"])
        else:
            bad = rng.choice(["1e300", "-1e300", "nan", "inf", "-inf", "abc", "", "1e9", "0x10",
                              "1e-400", "--", "9" * 400])
            if k == "rate":
                args = ["rate", rng.choice(names + ["no_such_agent", "x" * 40]),
                        rng.choice(["0", "-1", "2.5", "1e9", "abc", "1000001", bad])]
            elif k == "delta":
                args = ["delta", rng.choice(["pos", "or", "sideways"]),
                        rng.choice(["-1", "0", "1e300", "nan", "inf", "100", bad])]
            elif k == "target":
                args = ["target", "0.5", "0.5", "1.5"]
                args[rng.randint(1, 3)] = rng.choice([bad, "1e6", "-40", "1e300"])
            else:
                args = ["waypoint", "add", "0.5", "0.5"]
                args[rng.randint(2, 3)] = rng.choice([bad, "1e300", "-1e4"])
        self.expect(s, args, valid, k)

    # --- viewer clients -----------------------------------------------------------------------
    def viewer_client(self, s):
        if not s.viewer_port:
            return
        kind = self.rng.choice(["http", "ws_read", "ws_stuck", "ws_command"])
        try:
            c = socket.create_connection(("127.0.0.1", s.viewer_port), timeout=2)
        except OSError as e:
            self.violate("viewer", f"{s.name}: cannot connect to the viewer: {e}")
            return
        s.stats["clients"] += 1
        host = f"127.0.0.1:{s.viewer_port}"
        try:
            if kind == "http":
                path = self.rng.choice(["/", "/stats.json", "/main.js", "/../etc/passwd", "/nope"])
                c.sendall(f"GET {path} HTTP/1.1\r\nHost: {host}\r\n\r\n".encode())
            else:
                key = base64.b64encode(os.urandom(16)).decode()
                c.sendall((f"GET /ws HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           f"Sec-WebSocket-Version: 13\r\n\r\n").encode())
                if kind == "ws_stuck":
                    # Never read: a tiny receive buffer fills; the viewer must drop us, not block.
                    c.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
                if kind == "ws_command":
                    req = json.dumps({"op": "delta_pos", "value": 0.01, "id": 1}).encode()
                    mask = os.urandom(4)
                    c.sendall(bytes([0x81, 0x80 | len(req)]) + mask +
                              bytes(b ^ mask[i % 4] for i, b in enumerate(req)))
            c.setblocking(False)
            self.clients.append([time.monotonic() + self.rng.uniform(0.1, 4.0), c,
                                 kind != "ws_stuck"])
        except OSError:
            c.close()

    def service_clients(self):
        t = time.monotonic()
        keep = []
        for deadline, c, reads in self.clients:
            if reads:
                try:
                    while c.recv(65536):
                        pass
                except (BlockingIOError, OSError):
                    pass
            if t >= deadline:
                # Vanish without a close frame; half the time with a reset.
                if self.rng.random() < 0.5:
                    c.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                c.close()
            else:
                keep.append([deadline, c, reads])
        self.clients = keep

    # --- the server kill ----------------------------------------------------------------------
    def kill_server(self, s):
        pids = {a["pid"] for a in (s.read_registry() or s.registry) if a["pid"] > 0}
        pids |= set(s.hand)
        pids = {p for p in pids if alive(p)}
        self.log(f"{s.name}: SIGKILL the server ({s.server.pid}); agents {sorted(pids)}")
        s.down = True
        os.kill(s.server.pid, signal.SIGKILL)
        s.server.wait()
        t_kill = time.monotonic()
        s.killed |= pids
        left = set(pids)
        while left and time.monotonic() - t_kill < 10:
            for p in list(left):
                if not alive(p):
                    left.discard(p)
                    self.exit_times.append(time.monotonic() - t_kill)
            self.reap_orphans()
            time.sleep(0.01)
        worst = max(self.exit_times) if self.exit_times else 0.0
        if left:
            self.violate("server-death", f"{s.name}: agents {sorted(left)} still run 10 s "
                         "after their server's SIGKILL")
            for p in left:
                os.kill(p, signal.SIGCONT)
                os.kill(p, signal.SIGKILL)
        elif worst > self.a.exit_limit:
            self.violate("server-death", f"{s.name}: an agent took {worst:.2f} s to exit after "
                         f"its server's SIGKILL (limit {self.a.exit_limit} s)")
        s.stopped.clear()
        s.reap()
        time.sleep(0.2)
        self.check_trajectory(s)
        before = s.last_tick
        s.start_server(resume=True)
        want = f"resumed at tick {before}"

        s.down = True  # no chaos until the resumed server runs (while starting it refuses)

        def check_resume(tries=[0]):
            log = s.server_log()
            if want in log:
                code, out = s.bbctl("status", "--json", timeout=10)
                try:
                    running = code == 0 and json.loads(out).get("status") == "running"
                except ValueError:
                    running = False
                if running:
                    self.resumed_at = before
                    s.down = False
                    s.seen.clear()
                    self.log(f"{s.name}: {want}, running")
                    return
            tries[0] += 1
            if tries[0] > 300 or s.server.poll() is not None:
                self.violate("resume", f"{s.name}: the resumed server did not say '{want}' "
                             f"(log: {log.strip()[-300:]!r})")
                return
            self.later(0.2, check_resume)
        self.later(0.2, check_resume)

    def reap_orphans(self):
        """Agents whose server died are our children (subreaper): reap the exited ones."""
        ours = {s.server.pid for s in self.sessions if s.server}
        ours |= {s.viewer.pid for s in self.sessions if s.viewer}
        ours |= self.swap_pids
        for s in self.sessions:
            ours |= set(s.hand)
        for pid in children_of(os.getpid()):
            if pid not in ours and proc_state(pid) == "Z":
                try:
                    os.waitpid(pid, os.WNOHANG)
                except ChildProcessError:
                    pass

    # --- the run ------------------------------------------------------------------------------
    def run(self):
        duration = self.a.minutes * 60.0
        for s in self.sessions:
            s.start_server()
        deadline = time.monotonic() + 60
        while not all(s.read_registry() and all(a["state"] == "working" for a in s.registry)
                      for s in self.sessions):
            for s in self.sessions:
                if s.server.poll() is not None:
                    raise RuntimeError(f"{s.name}: the server exited at start: "
                                       f"{s.server_log().strip()[-400:]}")
            if time.monotonic() > deadline:
                raise RuntimeError("the sessions' agents did not all attach within 60 s")
            time.sleep(0.2)
        for s in self.sessions:
            s.start_viewer()
        print(f"soak: sessions {self.sessions[0].name} (realtime) and {self.sessions[1].name} "
              f"(lockstep) up; {self.a.minutes} min, seed {self.a.seed}; logs in {self.out}",
              flush=True)
        self.t0 = time.monotonic()
        kill_at = duration * self.rng.uniform(0.4, 0.6)
        killed_server = False
        next_act = 1.0
        next_reg = next_status = next_rss = next_progress = 0.0
        while self.now() < duration:
            t = self.now()
            if not killed_server and t >= kill_at:
                killed_server = True
                self.kill_server(self.sessions[1])
            due = [p for p in self.pending if p[0] <= time.monotonic()]
            self.pending = [p for p in self.pending if p[0] > time.monotonic()]
            for _, fn in due:
                fn()
            if t >= next_act:
                self.act()
                next_act = t + self.rng.uniform(0.1, 1.2)
            if t >= next_reg:
                for s in self.sessions:
                    if not s.down:
                        self.check_registry(s)
                next_reg = t + 0.25
            if t >= next_status:
                for s in self.sessions:
                    self.check_trajectory(s)
                    if not s.down:
                        self.check_status(s)
                    s.reap()
                    if s.viewer.poll() is not None:
                        self.violate("viewer", f"{s.name}: the viewer exited "
                                     f"(code {s.viewer.returncode})")
                        s.start_viewer()
                    if s.server.poll() is not None and not s.down:
                        self.violate("deaths", f"{s.name}: the server exited (code "
                                     f"{s.server.returncode}): {s.server_log().strip()[-300:]}")
                        s.down = True
                self.reap_orphans()
                next_status = t + 2.0
            if t >= next_rss:
                self.sample_rss()
                next_rss = t + 2.0
            if t >= next_progress:
                print(f"soak: {t / 60:5.1f} min: ticks " +
                      ", ".join(f"{s.mode} {s.last_tick}" for s in self.sessions) +
                      f"; violations {sum(self.viol_count.values())}", flush=True)
                next_progress = t + 60
            self.service_clients()
            time.sleep(0.05)
        self.finish()

    def finish(self):
        for _, c, _ in self.clients:
            c.close()
        self.clients = []
        for s in self.sessions:  # the last follow-ups: SIGCONT, resume what we paused
            for pid in list(s.stopped):
                if alive(pid):
                    os.kill(pid, signal.SIGCONT)
            s.stopped.clear()
        time.sleep(0.5)
        for s in self.sessions:
            if s.down or s.server.poll() is not None:
                continue
            code, out = s.bbctl("stop", timeout=30)
            if code != 0:
                self.violate("commands", f"{s.name}: bbctl stop -> {code}: {out}")
            try:
                s.server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.violate("deaths", f"{s.name}: the server did not end within 30 s of stop")
        t = time.monotonic()
        while any(alive(p) for s in self.sessions for p in s.hand) and time.monotonic() - t < 10:
            time.sleep(0.05)
        for s in self.sessions:
            if s.viewer and s.viewer.poll() is None:
                s.viewer.terminate()
                try:
                    s.viewer.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.violate("viewer", f"{s.name}: the viewer ignored SIGTERM for 10 s")
            self.check_trajectory(s)
        self.reap_orphans()
        left = self.check_shm_left()
        if left:
            self.violate("shm", f"left in /dev/shm after the stop: {left}")
        self.check_rss()

    def check_rss(self):
        duration = self.a.minutes * 60.0
        self.rss_rows = []
        for (session, role, pid), samples in sorted(self.rss.items()):
            span = samples[-1][0] - samples[0][0]
            if span < max(20.0, duration / 2) or len(samples) < 8:
                continue
            body = samples[max(1, len(samples) // 10):]
            q = max(1, len(body) // 4)
            first = statistics.median(k for _, k in body[:q])
            last = statistics.median(k for _, k in body[-q:])
            limit = first * (1 + self.a.rss_tolerance / 100.0) + 4096
            self.rss_rows.append((session, role, pid, span, first, last, max(k for _, k in samples)))
            if last > limit:
                self.violate("rss", f"{session}: {role} (pid {pid}) grew from {first / 1024:.1f} "
                             f"to {last / 1024:.1f} MiB over {span:.0f} s (limit "
                             f"{limit / 1024:.1f} MiB)")

    def summary(self):
        print("\nsoak summary")
        fmt = "{:<24} {:>12} {:>12}"
        print(fmt.format("", *[s.mode for s in self.sessions]))
        rows = [("session", *[s.name for s in self.sessions]),
                ("ticks (trajectory)", *[s.last_tick for s in self.sessions]),
                ("trajectory lines", *[s.lines for s in self.sessions]),
                ("server starts", *[s.server_starts for s in self.sessions])]
        for k in ("kills", "restarts", "stops", "swaps_ok", "swaps_refused", "valid", "hostile",
                  "clients", "registry_checks", "status_checks"):
            rows.append((k.replace("_", " "), *[s.stats[k] for s in self.sessions]))
        rows.append(("longest post gap s *", *[f"{s.max_gap:.2f}" for s in self.sessions]))
        rows.append(("  on the slot of", *[s.max_gap_agent for s in self.sessions]))
        for r in rows:
            print(fmt.format(*[str(x) for x in r]))
        print("* between registry samples (every 0.25 s) that saw a slot's count move")
        if self.exit_times:
            print(f"server kill: {len(self.exit_times)} agents exited in "
                  f"{min(self.exit_times):.2f}-{max(self.exit_times):.2f} s; resumed at tick "
                  f"{self.resumed_at}")
        if getattr(self, "rss_rows", None):
            print(f"\n{'process':<34} {'lived s':>8} {'RSS first MiB':>14} {'last MiB':>9} "
                  f"{'max MiB':>8}")
            for session, role, pid, span, first, last, peak in self.rss_rows:
                print(f"{session + ' ' + role + ' ' + str(pid):<34} {span:8.0f} "
                      f"{first / 1024:14.1f} {last / 1024:9.1f} {peak / 1024:8.1f}")
        names = ["finite", "ticks", "posting", "deaths", "commands", "swap", "server-death",
                 "resume", "shm", "rss", "viewer"]
        print("\ninvariant       violations")
        for n in names:
            print(f"{n:<15} {self.viol_count.get(n, 0)}")
        for v in self.violations:
            print(f"  {v}")

    def cleanup(self):
        """Every path ends here: nothing of ours keeps running, nothing stays in /dev/shm."""
        for s in self.sessions:
            for pid in list(s.stopped):
                if alive(pid):
                    os.kill(pid, signal.SIGCONT)
            procs = [p for p in ([s.server, s.viewer] + list(s.hand.values())) if p]
            for p in procs:
                if p.poll() is None:
                    p.kill()
            for p in procs:
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    pass
        t = time.monotonic()
        while time.monotonic() - t < 5:  # the servers' agents are ours now (subreaper)
            kids = [p for p in children_of(os.getpid()) if proc_state(p) not in (None, "Z")]
            for p in kids:
                try:
                    os.kill(p, signal.SIGCONT)
                    os.kill(p, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            for p in children_of(os.getpid()):
                try:
                    os.waitpid(p, os.WNOHANG)
                except ChildProcessError:
                    pass
            if not kids:
                break
            time.sleep(0.05)
        for n in self.check_shm_left():
            try:
                os.unlink(os.path.join("/dev/shm", n))
            except OSError:
                pass


def main():
    p = argparse.ArgumentParser(prog="soak.sh", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--minutes", type=float, required=True, help="length of the chaos (> 0)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default: from the clock)")
    p.add_argument("--bin", required=True, help="directory of the build's binaries")
    p.add_argument("--scene", required=True)
    p.add_argument("--out", required=True, help="folder for logs and trajectories")
    p.add_argument("--rss-tolerance", type=float, default=10.0, help="percent (default 10)")
    p.add_argument("--exit-limit", type=float, default=3.0,
                   help="seconds an agent may take to exit after its server's SIGKILL (default 3)")
    p.add_argument("--pace-us", type=int, default=5000,
                   help="the lockstep pacer's sleep per tick (default 5000: <= 200 ticks/s)")
    p.add_argument("--hz", type=float, default=100.0,
                   help="the realtime session's tick rate (default 100; a sanitizer build, several "
                   "times slower, needs a longer period for the agents' posts to be on time)")
    p.add_argument("--verbose", action="store_true", help="print every chaos action")
    a = p.parse_args()
    if not (a.hz >= 1 and a.hz <= 1000):
        p.error(f"--hz must be in [1, 1000], got {a.hz}")
    if not (a.minutes > 0 and math.isfinite(a.minutes)):
        p.error(f"--minutes must be a positive number, got {a.minutes}")
    if a.seed is None:
        a.seed = int(time.time()) % 100000
    for b in ("blackboard_server", "bbctl", "mkp_viewer", "probe_agent", "default_set.json"):
        if not os.path.exists(os.path.join(a.bin, b)):
            print(f"soak.sh: {os.path.join(a.bin, b)} not found (build the release preset, or "
                  "set MKP_BIN_DIR)", file=sys.stderr)
            return 2
    if not os.path.isfile(a.scene):
        print(f"soak.sh: scene {a.scene} not found", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)

    def on_signal(signum, _frame):
        raise Stop(signal.Signals(signum).name)
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, on_signal)
    signal.signal(signal.SIGPIPE, signal.SIG_IGN)

    soak = Soak(a)
    code = 0
    try:
        soak.run()
        soak.summary()
        code = 1 if soak.violations else 0
    except Stop as e:
        print(f"soak: stopped by {e}; cleaning up", file=sys.stderr)
        code = 130
    except Exception as e:  # a broken soak must still clean up, and say why it failed
        print(f"soak: error: {e}", file=sys.stderr)
        code = 2
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        soak.cleanup()
    if code == 1:
        print(f"soak: FAILED: {', '.join(sorted(soak.viol_count))} (logs in {a.out})",
              file=sys.stderr)
    elif code == 0:
        print(f"soak: all invariants held ({a.minutes} min, seed {a.seed})")
    return code


if __name__ == "__main__":
    sys.exit(main())
