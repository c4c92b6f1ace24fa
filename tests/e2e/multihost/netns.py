"""Hosts made of Linux network namespaces, joined by one bridge: the topology of a tracker
network (tracker hosts and a central host) on one machine, for tests/e2e/multihost and the scale
benchmark (deploy/bench/scale.py).

    with Topology("ldst123", ["central", "trk-a", "trk-b"]) as net:
        net.start("central", "gateway", [gateway_bin, ...], env={"LDST_SITE": "site-1"})
        net.link("trk-a", up=False)       # cut trk-a's link (its port on the bridge goes down)
        net.counters("trk-a")             # {"tx_bytes": ..., "rx_bytes": ..., ...} of its eth0
        net.set_hosts("trk-c", {"central.ldst": net.address["central"]})  # its /etc/hosts

Every host is a namespace "<prefix>-<host>" with lo and one interface eth0 on the private subnet
10.231.<net>.0/24 (central .1, then .11, .12, ... in the order given), plugged into the bridge br0
of the namespace "<prefix>-br". Nothing is added to the machine's own namespace: no route leads
out of these hosts. Processes start inside their host with the Cyclone DDS config of its role
(deploy/cyclonedds/central.xml or tracker.xml: unicast peers, eth0 only) and die with this
process (setpriv --pdeathsig). close() stops them and deletes every namespace (with its
interfaces) and the per-namespace files of /etc/netns (set_hosts); it runs on exit from the `with` block, also on failure, and on SIGTERM/SIGINT.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

CENTRAL = "central"


class NamespacesUnavailable(Exception):
    """Namespaces cannot be made here (not root, no CAP_SYS_ADMIN, no iproute2)."""


def _ip(*args, check=True):
    return subprocess.run(["ip", *args], check=check, capture_output=True, text=True)


class Topology:
    def __init__(self, prefix, hosts, repo_root, logs_dir, subnet=77, domain=0):
        if CENTRAL not in hosts:
            raise ValueError("the hosts must include 'central'")
        self.prefix = prefix
        self.hosts = list(hosts)
        self.repo_root = repo_root
        self.logs_dir = logs_dir
        self.subnet = subnet
        self.domain = domain
        self.procs = {}  # name -> (host, Popen)
        self.created = []  # namespaces made, deleted by close()
        self.etc_dirs = []  # /etc/netns/<ns> folders made by set_hosts, deleted by close()
        others = [h for h in self.hosts if h != CENTRAL]
        self.address = {CENTRAL: f"10.231.{subnet}.1"}
        for i, host in enumerate(others):
            self.address[host] = f"10.231.{subnet}.{11 + i}"
        self.port = {h: f"p{i}" for i, h in enumerate(self.hosts)}

    # ---- the namespaces ---------------------------------------------------------------------
    def ns(self, host):
        return f"{self.prefix}-{host}"

    def __enter__(self):
        self._previous = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
        for s in self._previous:
            signal.signal(s, self._on_signal)
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        return False

    def _on_signal(self, signum, _frame):
        self.close()
        sys.exit(128 + signum)

    def _add_ns(self, name):
        result = _ip("netns", "add", name, check=False)
        if result.returncode != 0:
            raise NamespacesUnavailable(f"'ip netns add {name}' failed: {result.stderr.strip()}")
        self.created.append(name)
        _ip("-n", name, "link", "set", "lo", "up")

    def _create(self):
        bridge = self.ns("br")
        self._add_ns(bridge)
        _ip("-n", bridge, "link", "add", "br0", "type", "bridge")
        _ip("-n", bridge, "link", "set", "br0", "up")
        for host in self.hosts:
            name = self.ns(host)
            self._add_ns(name)
            port = self.port[host]
            _ip("link", "add", "eth0", "netns", name, "type", "veth", "peer", "name", port,
                "netns", bridge)
            _ip("-n", bridge, "link", "set", port, "master", "br0")
            _ip("-n", bridge, "link", "set", port, "up")
            _ip("-n", name, "addr", "add", f"{self.address[host]}/24", "dev", "eth0")
            _ip("-n", name, "link", "set", "eth0", "up")

    def close(self):
        self.stop_all()
        while self.created:
            _ip("netns", "del", self.created.pop(), check=False)
        while self.etc_dirs:
            shutil.rmtree(self.etc_dirs.pop(), ignore_errors=True)
            try:
                os.rmdir("/etc/netns")  # when no other namespace has files there
            except OSError:
                pass

    def set_hosts(self, host, names):
        """The names `host` resolves: its /etc/hosts holds localhost and `names` ({name: address})
        only. `ip netns exec` bind-mounts /etc/netns/<ns>/hosts over /etc/hosts for each process it
        starts; the file is rewritten in place, so processes already running in `host` see the
        change at their next lookup. Its resolv.conf names no server (glibc then asks the
        namespace's own 127.0.0.1, where nothing answers): a name not in the file never resolves
        and no query leaves the host."""
        folder = f"/etc/netns/{self.ns(host)}"
        if folder not in self.etc_dirs:
            os.makedirs(folder, exist_ok=True)
            self.etc_dirs.append(folder)
            with open(f"{folder}/resolv.conf", "w") as f:
                f.write("# no name server: names come from /etc/hosts only (netns.py)\n")
        with open(f"{folder}/hosts", "w") as f:  # truncated in place: the same inode
            f.write("127.0.0.1 localhost\n")
            for name, address in names.items():
                f.write(f"{address} {name}\n")

    # ---- processes ------------------------------------------------------------------------
    def env(self, host, extra=None):
        role = "central" if host == CENTRAL else "tracker"
        env = dict(os.environ)
        env.update({
            "CYCLONEDDS_URI": f"file://{self.repo_root}/deploy/cyclonedds/{role}.xml",
            "LDST_INTERFACE": "eth0",
            "LDST_ADDRESS": self.address[host],
            "LDST_CENTRAL": self.address[CENTRAL],
            "LDST_MAX_PARTICIPANTS": "9",
        })
        env.update(extra or {})
        return env

    def command(self, host, args):
        return ["ip", "netns", "exec", self.ns(host), "setpriv", "--pdeathsig", "TERM", "--",
                *map(str, args)]

    def start(self, host, name, args, env=None):
        """Starts `args` inside `host`; stdout/stderr to <logs>/<name>.out/.log."""
        if name in self.procs and self.procs[name][1].poll() is None:
            raise RuntimeError(f"{name} is already running")
        out = open(os.path.join(self.logs_dir, f"{name}.out"), "ab")
        err = open(os.path.join(self.logs_dir, f"{name}.log"), "ab")
        proc = subprocess.Popen(self.command(host, args), env=self.env(host, env), stdout=out,
                                stderr=err, stdin=subprocess.DEVNULL)
        out.close()
        err.close()
        self.procs[name] = (host, proc)
        return proc

    def run(self, host, args, env=None, timeout=60):
        """Runs `args` inside `host` to its end; a CompletedProcess with text output."""
        return subprocess.run(self.command(host, args), env=self.env(host, env), timeout=timeout,
                              capture_output=True, text=True, stdin=subprocess.DEVNULL)

    def alive(self, name):
        return name in self.procs and self.procs[name][1].poll() is None

    def stop(self, name, grace_s=8.0):
        """SIGTERM, then SIGKILL after grace_s; returns the exit code."""
        _host, proc = self.procs[name]
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(grace_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return proc.returncode

    def stop_all(self):
        for _host, proc in self.procs.values():
            if proc.poll() is None:
                proc.terminate()
        deadline = time.monotonic() + 8.0
        for _host, proc in self.procs.values():
            try:
                proc.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def tail(self, name, lines=15):
        path = os.path.join(self.logs_dir, f"{name}.log")
        try:
            with open(path, errors="replace") as f:
                return "".join(f.readlines()[-lines:])
        except OSError:
            return ""

    # ---- the links ------------------------------------------------------------------------
    def link(self, host, up):
        """Plugs (up=True) or cuts host's link: its port on the bridge goes up or down."""
        _ip("-n", self.ns("br"), "link", "set", self.port[host], "up" if up else "down")

    def counters(self, host):
        """The statistics of host's eth0: rx_bytes, tx_bytes, rx_packets, tx_packets, ..."""
        out = _ip("-n", self.ns(host), "-s", "-j", "link", "show", "dev", "eth0").stdout
        stats = json.loads(out)[0]["stats64"]
        return {f"rx_{k}": v for k, v in stats["rx"].items()} | {
            f"tx_{k}": v for k, v in stats["tx"].items()}
