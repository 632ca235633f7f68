"""Test configuration.

BLAS threads are capped *before* numpy is imported: the solver does many tiny dense
operations in tight loops, where a threaded BLAS only adds overhead and can change the
last bits of results between runs.
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault("MPLBACKEND", "Agg")
