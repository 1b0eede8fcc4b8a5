"""How much memory this process can still take, for the up-front size checks of maps and runs."""

from __future__ import annotations

import os

__all__ = ["available_bytes"]


def available_bytes() -> int:
    """MemAvailable of /proc/meminfo, else the physical memory, else a very large number."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (OSError, ValueError, AttributeError):
        return 2**62
