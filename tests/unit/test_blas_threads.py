"""The command line puts BLAS on one thread (OpenBLAS's idle workers spin after each
multithreaded product and take CPU from the reductions), unless the user set the thread
count; the Python API (``import grmtool``) leaves the user's BLAS alone."""
from __future__ import annotations

import os
import subprocess
import sys

CHECK = ("import {module}, os, numpy; "
         "print(os.environ.get('OPENBLAS_NUM_THREADS'), os.environ.get('MKL_NUM_THREADS'))")


def _run(env_extra: dict, module: str = "grmtool.cli.app") -> list[str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    env.update(env_extra)
    return subprocess.run([sys.executable, "-c", CHECK.format(module=module)], env=env,
                          capture_output=True, text=True, check=True).stdout.split()


def test_blas_one_thread_by_default_on_the_command_line():
    assert _run({}) == ["1", "1"]


def test_blas_threads_the_users_when_set():
    assert _run({"OPENBLAS_NUM_THREADS": "2", "MKL_NUM_THREADS": "3"}) == ["2", "3"]


def test_the_python_api_leaves_blas_alone():
    assert _run({}, module="grmtool") == ["None", "None"]
