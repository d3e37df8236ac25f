"""The C allocator's handling of large blocks, for processes whose peak memory matters.

glibc's malloc serves a block of at least its mmap threshold with a mapping of its own, given
back to the operating system when freed; smaller blocks come from its heaps, which keep freed
memory for reuse. The threshold starts at 128 KiB and rises to the size of each large block
freed (up to 32 MiB), so that after SUMO's Parquet writer or pyarrow's reader freed buffers of a
few MiB, the next ones of that size come from the heaps, whose high-water mark then stays: the
peak memory of a long run grew with its duration (measured on the 6 h peak of the day
scenario: the stepping process 512 MiB with glibc's default, 358 MiB with a fixed 1 MiB; the
passes 440 and 395 MiB). A fixed threshold (``mallopt(M_MMAP_THRESHOLD)``, which also turns the
rise off) keeps every block of 1 MiB or more out of the heaps; smaller ones (a pass chunk's
columns of 50 000 values) are still reused from them (a threshold of 256 KiB made the passes
30 % slower).
"""

from __future__ import annotations

import ctypes
import functools
import sys

#: Blocks of this size or more get their own mapping, returned when freed [bytes].
MMAP_THRESHOLD_BYTES = 1 << 20
_M_MMAP_THRESHOLD = -3  # glibc's malloc.h


@functools.cache
def _libc():
    """glibc's C library, or None (another platform or C library)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt, libc.malloc_trim  # noqa: B018 (glibc's, not musl's)
    except (OSError, AttributeError):
        return None
    return libc


def return_large_blocks(threshold: int = MMAP_THRESHOLD_BYTES) -> bool:
    """Fix glibc's mmap threshold at *threshold* for this process; False where there is no glibc.

    Process-wide and for the rest of the process's life (blocks allocated before keep where they
    are).
    """
    libc = _libc()
    return libc is not None and bool(libc.mallopt(_M_MMAP_THRESHOLD, int(threshold)))


def release_free_memory() -> None:
    """Give the free pages inside glibc's heaps back to the OS (``malloc_trim(0)``).

    What a pass chunk freed (blocks under the mmap threshold) stays in the heaps, in holes
    between the blocks still in use, and the heaps' resident size grew chunk after chunk over a
    day (the passes of the day scenario: 274 to 447 MiB; trimmed after every chunk, 220 to
    330 MiB, for 2 % of the passes' time).
    """
    libc = _libc()
    if libc is not None:
        libc.malloc_trim(0)
