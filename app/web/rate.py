"""Per-client rate limits: a token bucket for each client, so one screen (or a
script posing as one) cannot queue solves or uploads faster than a coach would."""

from __future__ import annotations

import threading
import time


class RateLimit:
    def __init__(self, per_second: float, burst: int, clock=time.monotonic):
        self.rate = per_second
        self.burst = float(burst)
        self.clock = clock
        self._buckets: dict[object, tuple[float, float]] = {}  # key -> (tokens, when)
        self._lock = threading.Lock()  # callbacks run in viser's thread pool

    def allow(self, key: object) -> bool:
        """Take one token for key; False when its bucket is empty. None (the server
        itself, or a test setting a value) is never limited."""
        if key is None:
            return True
        now = self.clock()
        with self._lock:
            tokens, then = self._buckets.get(key, (self.burst, now))
            tokens = min(self.burst, tokens + (now - then) * self.rate)
            if tokens < 1.0:
                self._buckets[key] = (tokens, now)
                return False
            self._buckets[key] = (tokens - 1.0, now)
            return True

    def forget(self, key: object) -> None:
        """Drop a client's bucket (it left), so the table stays as small as the room."""
        with self._lock:
            self._buckets.pop(key, None)


# A coach presses Solve a few times a minute and imports a session now and then.
SOLVE = dict(per_second=0.5, burst=3)
UPLOAD = dict(per_second=0.1, burst=3)
GUI_UPDATES = dict(per_second=120.0, burst=240)  # a slider dragged sends about 60 a second
CLICKS = dict(per_second=2.0, burst=10)  # Add measured kick, Calibrate, downloads
PICTURES = dict(per_second=0.1, burst=2)  # a browser render holds a thread up to 30 s
NOTICES = dict(per_second=0.5, burst=2)  # refusal notices, so a flood is not echoed back
