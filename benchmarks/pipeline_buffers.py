"""The analysis pipeline's reused output buffers: time of one run of the chunk driver
(grmtool.analysis.pipeline.drive, generated kernel) over a trajectory in memory, by the
size of its buffer ring. The sink does nothing, so what differs is the kernel's first
touches of new output memory (~456 bytes per sample of paper-3dof).

    python benchmarks/pipeline_buffers.py [samples] [rounds]

Ring sizes: 1 (a sink that holds no chunk: --no-spectra), 3 (the spectra thread holds
2: the sizes the pipeline picks), 4 (the fixed size before the pipeline), none (new
outputs every chunk). Rounds alternate the sizes, so that load from outside hits each alike.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from grmtool import load_mechanism
from grmtool.analysis import pipeline
from grmtool.dynamics.parallel import BufferRing
from grmtool.trajectory.cycle import Dwell, Move, duty_cycle

ROOT = Path(__file__).resolve().parents[1]


class _Nothing:
    holds_chunks = 0

    def add(self, r):
        pass


def main(samples: int = 1_000_000, rounds: int = 3) -> None:
    mech = load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    rate = samples / 1.9 / max(1, samples // 1_000_000)
    tr = duty_cycle([0, 0, 0], [Move([1.0, 0.5, -0.3], 0.9), Dwell(0.1)], return_to_start=True,
                    return_duration=0.9, repeat=max(1, samples // 1_000_000), rate_hz=rate)
    print(f"paper-3dof, {tr.t.size} samples, chunks of 200000, generated kernel")
    sizes = [1, 3, 4, None]
    times = {s: [] for s in sizes}
    pipeline.drive(mech, pipeline.array_chunks(tr, 200_000), [_Nothing()], engine="generated")
    real = pipeline.buffer_ring
    try:
        for _ in range(rounds):
            for size in sizes:
                pipeline.buffer_ring = lambda sinks, size=size: (None if size is None
                                                                 else BufferRing(size))
                tic, cpu = time.perf_counter(), time.process_time()
                pipeline.drive(mech, pipeline.array_chunks(tr, 200_000), [_Nothing()],
                               engine="generated")
                times[size].append((time.perf_counter() - tic, time.process_time() - cpu))
    finally:
        pipeline.buffer_ring = real
    for size in sizes:
        wall = np.median([w for w, _ in times[size]])
        cpu = np.median([c for _, c in times[size]])
        print(f"ring {str(size):>4}: wall {wall:.3f} s, CPU {cpu:.3f} s (median of {rounds})")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
