"""Retry: send a request again after a :class:`TransientError`, with exponential backoff.

The wait before retry n is ``backoff * 2**(n-1)``, or the server's ``Retry-After`` when it gave
one; either is capped at ``max_backoff`` so a server asking for an hour cannot stall a run.
After the last try the error becomes a ``ModelUnavailableError`` that says how many tries it
took.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import replace

from brainnav.errors import ModelUnavailableError
from brainnav.models.base import Model, Reply, Request, TransientError, Wrapper

log = logging.getLogger(__name__)


class Retry(Wrapper):
    def __init__(self, inner: Model, retries: int = 4, backoff: float = 1.0,
                 max_backoff: float = 30.0,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        super().__init__(inner)
        self.retries = retries
        self.backoff = backoff
        self.max_backoff = max_backoff
        self._sleep = sleep  # a test passes a fake clock

    def wait(self, retry: int, error: TransientError) -> float:
        """Seconds to wait before retry number ``retry`` (1 for the first)."""
        if error.retry_after is not None:
            return min(self.max_backoff, error.retry_after)
        return min(self.max_backoff, self.backoff * 2.0 ** (retry - 1))

    def complete(self, request: Request) -> Reply:
        last: TransientError | None = None
        for attempt in range(self.retries + 1):
            if last is not None:
                wait = self.wait(attempt, last)
                log.warning("model request failed (%s); retry %d of %d in %.2f s", last.reason,
                            attempt, self.retries, wait)
                self._sleep(wait)
            try:
                reply = self.inner.complete(request)
            except TransientError as error:
                last = error
                continue
            # the recorder keeps how many requests the answer took, failed ones included
            return replace(reply, requests=reply.requests + attempt)
        assert last is not None
        tries = self.retries + 1
        raise ModelUnavailableError(f"{last.where} did not answer after {tries} "
                                    f"{'try' if tries == 1 else 'tries'}: {last.reason}")


__all__ = ["Retry"]
