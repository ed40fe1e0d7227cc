"""The analysis: arrays in, :class:`~grmtool.analysis.results.Results` out.

- :mod:`.api`: :func:`analyze` (a trajectory in memory) and :func:`analyze_file` (a file
  into an analysis folder), the public API;
- :mod:`.pipeline`: the one chunked pipeline (sources of chunks, the driver, sinks);
- :mod:`.solve`: :func:`inverse_dynamics` on one chunk and :func:`build_results`;
- :mod:`.engine`: the engine policy (:func:`pick_engine`) and the compiled runs;
- :mod:`.profile`: where the time of a run goes.
"""
from .api import analyze, analyze_file
from .engine import (ENGINES, GENERATED_MIN_SAMPLES, GENERIC_MIN_SAMPLES, METHOD_ENGINES,
                     METHODS, Engine, Method, check_engine, compiled_kernel, generic_worth_it,
                     pick_engine, run_compiled, run_compiled_threads)
from .engine import _generic_worth_it  # noqa: F401  (the name its callers knew)
from .pipeline import CHUNK_SAMPLES, Collector, array_chunks, collect, drive, file_chunks
from .profile import profile_chunk
from .solve import build_results, inverse_dynamics

__all__ = [
    "CHUNK_SAMPLES", "Collector", "ENGINES", "Engine", "GENERATED_MIN_SAMPLES",
    "GENERIC_MIN_SAMPLES", "METHODS", "METHOD_ENGINES", "Method", "analyze", "analyze_file",
    "array_chunks", "build_results", "check_engine", "collect", "compiled_kernel", "drive",
    "file_chunks", "generic_worth_it", "inverse_dynamics", "pick_engine", "profile_chunk",
    "run_compiled", "run_compiled_threads",
]
