"""No DDS packet of the test run leaves loopback.

A raw packet socket on every interface counts RTPS packets while a node process and the test's
own node discover each other and exchange service calls: they must appear on `lo` (which proves
the capture sees them) and nowhere else. Needs CAP_NET_RAW (root), as CI and this machine have.
"""
import socket
import threading
from pathlib import Path

from lff_msgs.srv import QueryVelocity

ETH_P_ALL = 0x0003


def interfaces_up():
    """Interfaces with IFF_UP set: a packet can leave only through one of these."""
    return sorted(p.name for p in Path("/sys/class/net").iterdir()
                  if int((p / "flags").read_text(), 16) & 0x1)


class RtpsCounter:
    """Counts packets whose payload carries the RTPS magic, per interface, in a thread."""

    def __init__(self, names):
        self.counts = {n: 0 for n in names}
        self._socks = {}
        for name in names:
            s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
            s.bind((name, 0))
            s.settimeout(0.1)
            self._socks[name] = s
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._run, args=(n,), daemon=True)
                         for n in names]

    def _run(self, name):
        sock = self._socks[name]
        while not self._stop.is_set():
            try:
                data, addr = sock.recvfrom(65535)
            except socket.timeout:
                continue
            # On lo every packet is seen twice (outgoing and incoming): count incoming only.
            if b"RTPS" in data and not (name == "lo" and addr[2] == socket.PACKET_OUTGOING):
                self.counts[name] += 1

    def __enter__(self):
        for t in self._threads:
            t.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        for t in self._threads:
            t.join()
        for s in self._socks.values():
            s.close()


def test_dds_traffic_stays_on_loopback(ros, launch):
    names = interfaces_up()
    assert "lo" in names
    with RtpsCounter(names) as counter:
        launch.run("lff_learner", "learner", name="learner_loopback",
                   remaps={"__node": "learner_loopback"}, wait_node="learner_loopback")
        client = ros.client(QueryVelocity, "/learner_loopback/query_velocity")
        for _ in range(20):
            ros.call(client, QueryVelocity.Request(position=[0.0]))
        ros.wait_until(lambda: counter.counts["lo"] > 0, 10.0, "RTPS packets on lo")
    assert counter.counts["lo"] > 0, "the capture saw no RTPS packet at all"
    leaked = {n: c for n, c in counter.counts.items() if n != "lo" and c}
    assert not leaked, f"RTPS packets left loopback: {leaked}"
