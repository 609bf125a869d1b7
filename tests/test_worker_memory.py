"""Workers keep freed memory for the next chunk (explorer.runner.tasks.retain_freed_memory)."""

import platform
import subprocess
import sys

import pytest

_PROBE = """
import resource, sys
import numpy as np
if sys.argv[1] == "retain":
    from explorer.runner.tasks import retain_freed_memory
    assert retain_freed_memory()
import ctypes, ctypes.util
# what dask's nannies give a worker (distributed's nanny.pre-spawn-environ)
if sys.argv[1] == "nanny":
    ctypes.CDLL(ctypes.util.find_library("c")).mallopt(-1, 65536)
a = np.ones(125_000)              # 1 MB: too small for a huge page (2 MB)
del a
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(20):
    a = np.ones(125_000)
    del a
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc",
                    reason="mallopt is glibc's")
def test_freed_memory_is_reused_without_page_faults():
    """A 1 MB array allocated and freed 20 times: with the nannies' MALLOC_TRIM_THRESHOLD_ of
    64 kB (which also fixes glibc's mmap threshold at 128 kB) each of its 245 pages of 4 kB
    comes from the system every time, 20 x 245 = 4,900 page faults (measured so); with the
    heap kept (mallopt M_MMAP_THRESHOLD 32 MB, M_TRIM_THRESHOLD 256 MB) the pages are the
    same ones, and faults are next to none (measured 0) (glibc's mallopt(3)). 1 MB is too
    small for a transparent huge page (2 MB), so the count does not depend on the host's
    huge-page setting."""
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", _PROBE, mode], check=True,
                             capture_output=True, text=True).stdout
        return int(out.split()[-1])

    assert faults("nanny") >= 20 * 200
    assert faults("retain") < 100
