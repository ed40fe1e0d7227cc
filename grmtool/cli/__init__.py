"""The command-line interface: a thin typer layer over the Python API."""
import os

# The command line runs BLAS on one thread unless the user sets the thread count (read
# when numpy is first imported, which grmtool's package import does not do): grmtool's
# matrix products are small per sample, and after each multithreaded one (the joint
# angles G θ of a chunk) OpenBLAS's worker threads spin for a while, taking CPU from the
# reductions and kernels that run next (~2 s of CPU in a 10⁷-sample `analyze
# --summary-only`; docs/performance.md). The Python API leaves the user's BLAS alone.
for _blas in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas, "1")
