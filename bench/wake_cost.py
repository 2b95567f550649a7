"""CPU cost of one message delivery into an rclpy node process, per executor and reading style.

A publisher process sends ``--rate`` messages per second (rosgraph_msgs/Clock or
nav_msgs/Odometry) for ``--seconds``; a subscriber process receives them with

* ``single``: ``SingleThreadedExecutor`` + a callback (rclpy's default executor),
* ``events``: ``rclpy.experimental.EventsExecutor`` + a callback (what fma nodes use),
* ``events_raw``: the same with a raw subscription (no conversion into a Python message),
* ``polled``: no executor at all; the process takes what arrived every 10 ms
  (``fma_msgs_py.polled``, what the recorder and the launcher do),
* ``sim_time_idle``: a node with ``use_sim_time`` that subscribes to nothing: the cost of
  following ``/clock`` alone with rclpy's TimeSource (only with ``--type clock``),
* ``sim_time_lean``: the same with ``fma_msgs_py.sim_clock.LeanTimeSource`` (fma's nodes),

and the subscriber's user + system CPU time (psutil) divided by the messages it got is
the cost per delivery. The publisher's CPU is reported too. Prints one JSON object.

Usage: python bench/wake_cost.py [--rate 200] [--seconds 8] [--type clock|odometry]
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time

import psutil

from fma_sim.campaign.worker_domains import own_domain

MODES = ('single', 'events', 'events_raw', 'polled', 'sim_time_idle', 'sim_time_lean')

_SUBSCRIBER = r'''
import sys, time, threading, rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
mode, kind, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
from rosgraph_msgs.msg import Clock
from nav_msgs.msg import Odometry
msg_type = Clock if kind == 'clock' else Odometry
topic = '/clock' if kind == 'clock' else '/bench/odom'
rclpy.init()
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                 reliability=ReliabilityPolicy.BEST_EFFORT)
count = [0]
def cb(_m):
    count[0] += 1
if mode in ('sim_time_idle', 'sim_time_lean'):
    node = Node('bench_sub', parameter_overrides=[rclpy.parameter.Parameter('use_sim_time', value=True)])
    if mode == 'sim_time_lean':
        from fma_msgs_py.sim_clock import use_lean_clock
        use_lean_clock(node)
else:
    node = Node('bench_sub')
if mode == 'polled':
    from fma_msgs_py.polled import PolledSubscription
    sub = PolledSubscription(node, msg_type, topic, qos, raw=False)
elif not mode.startswith('sim_time'):
    node.create_subscription(msg_type, topic, cb, qos, raw=(mode == 'events_raw'))
if mode in ('events', 'events_raw', 'sim_time_idle', 'sim_time_lean'):
    from rclpy.experimental import EventsExecutor
    ex = EventsExecutor()
elif mode == 'single':
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor()
else:
    ex = None
if ex is not None:
    ex.add_node(node)
import signal
stop = threading.Event()
signal.signal(signal.SIGINT, lambda *_: stop.set())
print('ready', flush=True)
while not stop.is_set():
    if ex is not None:
        ex.spin_once(timeout_sec=0.1)
    else:
        time.sleep(0.01)
        count[0] += len(sub.take_all())
if mode == 'polled':
    count[0] += len(sub.take_all())
if mode.startswith('sim_time'):
    count[0] = -1
print('count', count[0], flush=True)
'''

_PUBLISHER = r'''
import sys, time, rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
kind, rate, seconds = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
from rosgraph_msgs.msg import Clock
from nav_msgs.msg import Odometry
rclpy.init()
node = Node('bench_pub')
qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                 reliability=ReliabilityPolicy.BEST_EFFORT)
msg_type = Clock if kind == 'clock' else Odometry
pub = node.create_publisher(msg_type, '/clock' if kind == 'clock' else '/bench/odom', qos)
while pub.get_subscription_count() == 0:
    time.sleep(0.01)
time.sleep(0.5)
msg = msg_type()
period = 1.0 / rate
t0 = time.monotonic()
n = 0
while time.monotonic() - t0 < seconds:
    n += 1
    if kind == 'clock':
        msg.clock.sec, msg.clock.nanosec = divmod(n * 5_000_000, 1_000_000_000)
    pub.publish(msg)
    time.sleep(max(0.0, t0 + n * period - time.monotonic()))
print('sent', n, flush=True)
'''


def _cpu(proc: psutil.Process) -> float:
    t = proc.cpu_times()
    return t.user + t.system


def run_mode(mode: str, kind: str, rate: float, seconds: float, env: dict) -> dict:
    sub = subprocess.Popen([sys.executable, '-c', _SUBSCRIBER, mode, kind, str(seconds)],
                           stdout=subprocess.PIPE, text=True, env=env)
    assert sub.stdout is not None
    assert sub.stdout.readline().strip() == 'ready'
    s = psutil.Process(sub.pid)
    cpu0 = _cpu(s)
    pub = subprocess.Popen([sys.executable, '-c', _PUBLISHER, kind, str(rate), str(seconds)],
                           stdout=subprocess.PIPE, text=True, env=env)
    p = psutil.Process(pub.pid)
    pub_cpu = 0.0
    while pub.poll() is None:
        try:
            pub_cpu = _cpu(p)
        except psutil.Error:
            break
        time.sleep(0.2)
    sent = int(pub.stdout.read().split()[-1])
    time.sleep(0.3)
    cpu1 = _cpu(s)
    sub.send_signal(signal.SIGINT)
    out = sub.stdout.read()
    sub.wait()
    got = int(out.split()[-1])
    received = sent if got < 0 else got
    used = cpu1 - cpu0
    return {'mode': mode, 'sent': sent, 'received': received,
            'subscriber_cpu_s': round(used, 3),
            'subscriber_us_per_message': round(1e6 * used / max(received, 1), 1),
            'subscriber_cores_at_rate': round(used / seconds, 4),
            'publisher_cpu_s_approx': round(pub_cpu, 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--rate', type=float, default=200.0, help='messages per second (default 200)')
    ap.add_argument('--seconds', type=float, default=8.0, help='seconds per mode (default 8)')
    ap.add_argument('--type', choices=('clock', 'odometry'), default='clock')
    ap.add_argument('--modes', nargs='+', choices=MODES, default=list(MODES))
    args = ap.parse_args()
    own_domain()
    env = dict(os.environ)
    results = []
    for mode in args.modes:
        if mode.startswith('sim_time') and args.type != 'clock':
            continue
        print(f'[wake_cost] {mode} ...', file=sys.stderr, flush=True)
        results.append(run_mode(mode, args.type, args.rate, args.seconds, env))
    print(json.dumps({'bench': 'wake_cost', 'type': args.type, 'rate_hz': args.rate,
                      'seconds': args.seconds, 'load_average_1min': os.getloadavg()[0],
                      'results': results}, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
