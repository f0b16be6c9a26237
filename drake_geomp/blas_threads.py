"""One BLAS thread for the library's numerical work.

The connection, the objectives and the coordinate solve work on many small
matrices (3 x 3 to a few hundred rows). A threaded BLAS (OpenBLAS spins up
a thread per core) gains nothing there and loses a great deal when cores
are shared: a 320 x 64 SVD took 80 ms of CPU with two threads on a busy
2-core machine and 0.8 ms with one (benchmarks/connection.py measures the
effect on the connection). The command line and ``optimize_gait`` run
inside ``single_threaded_blas``; the previous limits come back on exit.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits


def single_threaded_blas():
    """A context in which BLAS (and LAPACK) calls use one thread."""
    return threadpool_limits(limits=1, user_api="blas")
