"""One progress bar per campaign (done / total, rate, time left) and a running summary line;
quiet when stderr is not a terminal."""
from __future__ import annotations

import sys


class CampaignProgress:
    def __init__(self, name: str, total: int, initial: int, enabled: bool | None) -> None:
        from tqdm import tqdm
        show = sys.stderr.isatty() if enabled is None else enabled
        self.bar = tqdm(total=total, initial=initial, desc=name, unit='trial',
                        disable=not show, dynamic_ncols=True, file=sys.stderr, smoothing=0.1)

    def advance(self, summary: str) -> None:
        if summary:
            self.bar.set_postfix_str(summary, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()
