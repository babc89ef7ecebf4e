"""Timing of the independent 3-D check (``hrmplan check`` of a 3-D plan).

    .venv/bin/python bench/bench_check3.py [REPS]

Runs ``hrmplan check tests/data/strut-gate.scene.json tests/data/strut-gate.plan.json`` (the
command line's entry point in this process, reading the files and meshes every time) REPS
times (default 5) and prints the median wall and CPU seconds. The target is under 5 s.
"""

import contextlib
import io
import pathlib
import sys
import time

import numpy as np

from hrmplan import cli

DATA = pathlib.Path(__file__).resolve().parents[1] / "tests" / "data"


def main(reps: int = 5) -> None:
    args = ["check", str(DATA / "strut-gate.scene.json"), str(DATA / "strut-gate.plan.json")]
    wall, cpu = [], []
    for _ in range(reps):
        out = io.StringIO()
        t0, c0 = time.perf_counter(), time.process_time()
        with contextlib.redirect_stdout(out):
            code = cli.main(args)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        assert code == 0, out.getvalue()
    print(out.getvalue().strip())
    print(f"hrmplan check (3-D, strut-gate), {reps} runs: median wall {np.median(wall):.2f} s, "
          f"median CPU {np.median(cpu):.2f} s (min wall {min(wall):.2f} s)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
