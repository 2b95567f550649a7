"""With the project's Fast DDS profile and LOCALHOST discovery, a node's DDS sockets stay on the
loopback interface: every socket DDS listens on (discovery and data, the RTPS ports of the
domain) is bound to 127.0.0.1. Listed with psutil from the running node process."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from probe import Probe

pytestmark = pytest.mark.integration
LIB = Path(sys.executable).parent.parent / 'lib'
PB, DG = 7400, 250                      # RTPS port base and domain gain (RTPS 2.x §9.6.1.1)


def _rtps_ports(domain: int) -> set[int]:
    base = PB + DG * domain
    return {base, base + 1} | {base + off + 2 * pid for off in (10, 11) for pid in range(20)}


def test_node_sockets_bind_loopback_only(repo_root):
    env = dict(os.environ)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'].endswith('fastdds_test_profile.xml')
    proc = subprocess.Popen([str(LIB / 'fma_estimator/mocap_estimator')], cwd=repo_root,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    probe = Probe('loopback_probe')
    try:
        deadline = time.monotonic() + 30
        while 'mocap_estimator' not in probe.node.get_node_names():   # discovery still works
            assert time.monotonic() < deadline, 'the node was not discovered over loopback'
            time.sleep(0.1)
        sockets = psutil.Process(proc.pid).net_connections(kind='inet')
        bound = sorted({(c.laddr.ip, c.laddr.port) for c in sockets})
        print('bound:', bound)
        rtps = _rtps_ports(int(env['ROS_DOMAIN_ID']))
        listening = [(ip, port) for ip, port in bound if port in rtps]
        assert listening, bound
        assert all(ip == '127.0.0.1' for ip, _ in listening), bound
        # rmw_fastrtps adds an any-address unicast locator under LOCALHOST; Fast DDS opens
        # send-only sockets on ephemeral ports for it (docs/hardening.md): nothing else
        low, _ = (int(x) for x in Path('/proc/sys/net/ipv4/ip_local_port_range')
                  .read_text().split())
        others = [(ip, port) for ip, port in bound if ip != '127.0.0.1']
        assert all(port >= low for _, port in others) and len(others) <= 2, bound
    finally:
        probe.close()
        proc.terminate()
        proc.wait(timeout=10)
