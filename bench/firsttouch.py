#!/usr/bin/python3
# firsttouch.py -- what the first write to fresh memory costs on this
# machine: the page faults that the parse and the assembly of a large model
# pay once for every 4 KiB they fill (bench/README.md, "Models written with
# loops").  Maps MIB MiB (default 256) of anonymous memory, writes one byte
# in every 4 KiB page and times it, then writes them all again; the same
# with madvise(MADV_HUGEPAGE) (transparent huge pages, when the kernel
# offers them for madvise).  Best of REPEATS (default 3).
#
#   /usr/bin/python3 bench/firsttouch.py [MIB [REPEATS]]
import mmap
import sys
import time

mib = int(sys.argv[1]) if len(sys.argv) > 1 else 256
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
n, page = mib << 20, 4096


def touch(huge):
    m = mmap.mmap(-1, n, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    if huge:
        m.madvise(mmap.MADV_HUGEPAGE)
    t0 = time.perf_counter()
    for i in range(0, n, page):
        m[i] = 1
    t1 = time.perf_counter()
    for i in range(0, n, page):
        m[i] = 2
    t2 = time.perf_counter()
    m.close()
    return t1 - t0, t2 - t1


for huge in (0, 1):
    first, again = min(touch(huge) for _ in range(repeats))
    pages = n // page
    print("%-11s %d MiB: first touch %.3f s (%.2f us per 4 KiB page, %.2f s per GiB), touched again %.3f s"
          % ("huge pages" if huge else "4 KiB pages", mib, first, 1e6 * first / pages, first * 1024 / mib, again))
