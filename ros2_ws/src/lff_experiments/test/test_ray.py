"""The same jobs on a Ray cluster: a private head on 127.0.0.1 with 2 CPUs, started here and
stopped afterwards, also when a test fails."""
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from lff_experiments.local_cluster import LocalRayCluster


def processes_with(marker: bytes) -> dict[int, bytes]:
    """Live processes whose environment holds ``marker``: pid -> command line."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if marker in (entry / "environ").read_bytes():
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ")
        except OSError:  # gone meanwhile, or not ours to read
            continue
    return found


@pytest.fixture(scope="module")
def cluster():
    head = LocalRayCluster(num_cpus=2)
    head.start()
    marker = f"RAY_AUTH_TOKEN={head.env['RAY_AUTH_TOKEN']}".encode()
    try:
        yield head
    finally:
        head.stop()
        deadline = time.monotonic() + 30
        while processes_with(marker) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = processes_with(marker)
        assert not left, f"processes of the test's Ray cluster still running: {left}"


def cluster_processes(cluster):
    return processes_with(f"RAY_AUTH_TOKEN={cluster.env['RAY_AUTH_TOKEN']}".encode())


def test_ray_gives_the_table_of_the_local_pool(cluster, run_cli, small, tables, tmp_path):
    local = run_cli("run", "selfcheck", "--workers", "1", "--out", "local", *small)
    assert local.returncode == 0, local.stderr
    on_ray = run_cli("run", "selfcheck", "--ray", cluster.address, "--out", "ray", *small,
                     env=cluster.env)
    assert on_ray.returncode == 0, on_ray.stderr
    assert f"Ray cluster at {cluster.address}, 2 CPUs" in on_ray.stdout
    assert "9 jobs, 9 run now" in on_ray.stdout
    assert tables(tmp_path / "ray") == tables(tmp_path / "local")


def listening_inodes() -> dict[int, str]:
    """Socket inode -> local address of every listening TCP socket of the machine."""
    found = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":  # LISTEN
                found[int(fields[9])] = fields[1]
    return found


def is_loopback(hex_address: str) -> bool:
    host = hex_address.split(":")[0]
    if len(host) == 8:  # IPv4, little-endian: 127.x.x.x ends in 7F
        return host.endswith("7F")
    # IPv6: ::1, or an IPv4-mapped ::ffff:127.x.x.x
    return host == "00000000000000000000000001000000" or (
        host.startswith("0000000000000000FFFF0000") and host.endswith("7F"))


def listening_addresses(cluster) -> dict[int, str]:
    """Socket inode -> address of every listening TCP socket of the cluster's processes
    (and of its drivers, which hold its token too)."""
    listening = listening_inodes()
    ours = {}
    for pid in cluster_processes(cluster):
        try:
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:[") and int(target[8:-1]) in listening:
                    ours[int(target[8:-1])] = listening[int(target[8:-1])]
        except OSError:  # the process or the descriptor is gone meanwhile
            continue
    return ours


def test_the_cluster_listens_on_loopback_only(cluster):
    ours = listening_addresses(cluster)
    assert len(ours) >= 3, f"found too few listening sockets of the cluster: {ours}"
    assert all(is_loopback(address) for address in ours.values()), ours


def test_ctrl_c_cancels_the_running_ray_tasks(cluster, experiments_command, tmp_path):
    # 6 jobs of 60 s on 2 CPUs: interrupted once two are running
    proc = subprocess.Popen([experiments_command, "run", "selfcheck", "--ray", cluster.address,
                             "--seeds", "2", "--option", "sleep=60", "--out", "out"],
                            cwd=tmp_path, env=cluster.env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            stdin=subprocess.DEVNULL)

    def running_tasks():
        return [pid for pid, cmd in cluster_processes(cluster).items()
                if cmd.startswith(b"ray::execute")]
    try:
        deadline = time.monotonic() + 60
        while len(running_tasks()) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(running_tasks()) == 2, "the two CPUs are not running jobs"
        # a driver and busy workers listen on loopback only, too
        ours = listening_addresses(cluster)
        assert all(is_loopback(address) for address in ours.values()), ours
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert "interrupted: 0 of 6 jobs finished" in out
    deadline = time.monotonic() + 30
    while running_tasks() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not running_tasks()
