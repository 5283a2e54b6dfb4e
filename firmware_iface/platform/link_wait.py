"""Wait on several links at once (the HIL link and the ground-station link of one process)."""
from __future__ import annotations

import select

# A link without a file descriptor (in-memory, some pyserial URLs) cannot join a select: the wait is cut
# into slices this long, so the other links are still looked at this often.
SLICE_S = 0.005


def wait_readable_any(links, timeout_s: float) -> bool:
    """Return once any of `links` may be readable or `timeout_s` passed; True if one is readable (or may
    be: with a link that has no descriptor, after one slice of waiting on the first link)."""
    timeout_s = max(0.0, timeout_s)
    if len(links) == 1:
        return links[0].wait_readable(timeout_s)
    fds = [link.fileno() for link in links]
    if all(fd is not None for fd in fds):
        readable, _, _ = select.select(fds, [], [], timeout_s)
        return bool(readable)
    return links[0].wait_readable(min(timeout_s, SLICE_S)) or any(
        link.wait_readable(0.0) for link in links[1:])
