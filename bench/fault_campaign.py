"""Fault campaign as a bench: the figures of ``fma campaign faults`` (fma_sim.fault_campaign) as
JSON, for ``make bench``-style runs. The campaign itself and its figures are documented in
``fma campaign faults --help`` and docs/hardening.md.

    python bench/fault_campaign.py                 # 280 faults, ~3-5 min wall
    python bench/fault_campaign.py --faults 60 --output out/fault_campaign
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--faults', type=int, default=280, help='number of faults (default 280)')
    p.add_argument('--spacing', type=float, default=0.15,
                   help='sim seconds between faults (default 0.15)')
    p.add_argument('--output', type=Path, default=None,
                   help='bag directory (default out/fault_campaign-<time>)')
    p.add_argument('--domain', type=int, default=None, help='ROS_DOMAIN_ID to use')
    args = p.parse_args()
    if args.faults < 1 or not (math.isfinite(args.spacing) and args.spacing > 0):
        p.error('--faults must be >= 1 and --spacing > 0')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if args.domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    os.chdir(ROOT)
    from fma_sim.fault_campaign import run_campaign
    output = args.output or ROOT / 'out' / f'fault_campaign-{time.strftime("%Y%m%d-%H%M%S")}'
    print(json.dumps(run_campaign(args.faults, args.spacing, output), indent=1))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
