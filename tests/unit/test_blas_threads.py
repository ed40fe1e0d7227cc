"""Importing grmtool before numpy puts BLAS on one thread (OpenBLAS's idle workers spin
after each multithreaded product and take CPU from the reductions), unless the user
set the thread count."""
from __future__ import annotations

import os
import subprocess
import sys

CHECK = ("import grmtool, os, numpy; "
         "print(os.environ.get('OPENBLAS_NUM_THREADS'), os.environ.get('MKL_NUM_THREADS'))")


def _run(env_extra: dict) -> str:
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    env.update(env_extra)
    return subprocess.run([sys.executable, "-c", CHECK], env=env, capture_output=True,
                          text=True, check=True).stdout.split()


def test_blas_one_thread_by_default():
    assert _run({}) == ["1", "1"]


def test_blas_threads_the_users_when_set():
    assert _run({"OPENBLAS_NUM_THREADS": "2", "MKL_NUM_THREADS": "3"}) == ["2", "3"]
