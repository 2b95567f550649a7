"""Recorder load test: many topics from separate publisher processes, nothing lost. Prints JSON.

``--processes`` publisher processes each publish ``--topics / --processes`` topics of
``geometry_msgs/PoseStamped`` (reliable, keep last 1000) at ``--rate`` Hz per topic, for
``--duration`` wall seconds, every message numbered (``header.stamp.sec`` = sequence). The
recorder (`fma record`, its own process) records them; afterwards the bag is read and every
topic checked for the full, gap-free sequence: ``lost`` = sent - recorded.

The acceptance figure: >= 5 000 msg/s across >= 10 topics for 60 s with 0 lost:

    python bench/bag_throughput.py                      # 12 topics x 450 Hz = 5 400 msg/s, 60 s
    python bench/bag_throughput.py --duration 5         # a quick check

Set ROS_DOMAIN_ID (own number) and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST first.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def publisher_main(topics: list[str], rate: float, duration: float, wait: float) -> None:
    """One publisher process: prints ``{topic: sent}`` as JSON when done."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    rclpy.init()
    node = rclpy.create_node(f'load_pub_{os.getpid()}')
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                     reliability=ReliabilityPolicy.RELIABLE)
    pubs = {t: node.create_publisher(PoseStamped, t, qos) for t in topics}
    end = time.monotonic() + wait
    while time.monotonic() < end and not all(p.get_subscription_count() for p in pubs.values()):
        time.sleep(0.05)
    msg = PoseStamped()
    msg.header.frame_id = 'map'
    msg.pose.orientation.w = 1.0
    sent = {t: 0 for t in topics}
    start = time.monotonic()
    while True:
        now = time.monotonic() - start
        if now >= duration:
            break
        due = int(now * rate) + 1
        for t, p in pubs.items():
            while sent[t] < due:
                msg.header.stamp.sec = sent[t]
                msg.pose.position.x = float(sent[t])
                p.publish(msg)
                sent[t] += 1
        time.sleep(0.002)
    for p in pubs.values():                       # reliable: let the recorder catch up
        p.wait_for_all_acked(rclpy.duration.Duration(seconds=20.0))
    print(json.dumps(sent), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def count_bag(bag: Path) -> dict[str, dict]:
    from fma_sim.bag.reader import read_messages
    out = {}
    for topic, items in read_messages(bag).items():
        seqs = sorted({m.header.stamp.sec for _, m in items})
        out[topic] = {'recorded': len(items), 'unique': len(seqs),
                      'gap_free': seqs == list(range(len(seqs)))}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--topics', type=int, default=12)
    ap.add_argument('--processes', type=int, default=4)
    ap.add_argument('--rate', type=float, default=450.0, help='Hz per topic')
    ap.add_argument('--duration', type=float, default=60.0, help='wall seconds of publishing')
    ap.add_argument('--keep', action='store_true', help='keep the bag (printed)')
    ap.add_argument('--publisher', nargs='+', help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.publisher:
        publisher_main(args.publisher, args.rate, args.duration, wait=30.0)
        return 0
    tmp = Path(tempfile.mkdtemp(prefix='fma_bag_load_'))
    bag = tmp / 'load'
    fma = Path(sys.executable).parent / 'fma'
    names = [f'/load/topic_{i:02d}' for i in range(args.topics)]
    rec = subprocess.Popen([str(fma), 'record', '-o', str(bag), '--quiet', *names],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in rec.stdout:
        if ' ready in ' in line:
            break
    log: list[str] = []
    threading.Thread(target=lambda: log.extend(rec.stdout), daemon=True).start()
    groups = [names[i::args.processes] for i in range(args.processes)]
    t0 = time.monotonic()
    pubs = [subprocess.Popen([sys.executable, __file__, '--rate', str(args.rate), '--duration',
                              str(args.duration), '--publisher', *g], stdout=subprocess.PIPE,
                             text=True) for g in groups if g]
    sent: dict[str, int] = {}
    try:
        for p in pubs:
            out, _ = p.communicate(timeout=args.duration + 120)
            sent.update(json.loads(out.strip().splitlines()[-1]))
    finally:
        for p in pubs:
            if p.poll() is None:
                p.kill()
        time.sleep(1.0)
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=60)
    wall = time.monotonic() - t0
    counted = count_bag(bag)
    total_sent = sum(sent.values())
    total_rec = sum(c['unique'] for c in counted.values())
    result = {
        'topics': len(names), 'publisher_processes': len(pubs), 'rate_per_topic_hz': args.rate,
        'duration_s': args.duration, 'sent': total_sent, 'recorded': total_rec,
        'lost': total_sent - total_rec,
        'offered_msg_per_s': round(total_sent / args.duration, 1),
        'gap_free_topics': sum(c['gap_free'] for c in counted.values()),
        'bag_bytes': sum(f.stat().st_size for f in bag.glob('*.mcap')),
        'wall_s': round(wall, 1),
        'per_topic_lost': {t: sent[t] - counted.get(t, {}).get('unique', 0) for t in names
                           if sent.get(t, 0) != counted.get(t, {}).get('unique', 0)},
    }
    if args.keep:
        result['bag'] = str(bag)
    else:
        import shutil
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(result, indent=2))
    return 0 if result['lost'] == 0 else 1


if __name__ == '__main__':
    sys.path.insert(0, str(ROOT / 'src' / 'fma_sim'))
    raise SystemExit(main())
