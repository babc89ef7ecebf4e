"""End-to-end timing of the Python kinematics API (numpy in, numpy out).

    .venv/bin/python bench/bench_python_kinematics.py [N]

Reports the median over repetitions of ns per configuration for a batch of N (default 10,000)
configurations, and, for comparison, a numpy-vectorised POE over the same batch.
"""

import sys
import time

import numpy as np

import hrmplan


def median_ns_per_config(f, n, reps=15):
    """(wall, CPU) medians in ns per configuration; on a machine shared with other builds the
    CPU time of this thread (the call runs on it, GIL released or not) is the better measure."""
    f()  # warm-up
    wall, cpu = [], []
    for _ in range(reps):
        t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
        f()
        wall.append(time.perf_counter_ns() - t0)
        cpu.append(time.thread_time_ns() - c0)
    return float(np.median(wall)) / n, float(np.median(cpu)) / n


def numpy_poe_backbone(Q, dl=128.5):
    """The straightforward numpy-vectorised POE (Rodrigues per joint, batched matmuls)."""
    n = Q.shape[0]
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    pts = [np.zeros((n, 3))]
    for k in range(8):
        qk = np.array([k * dl, 0, 0])
        axes = [(0, 0, 1), (0, -1, 0)] if k % 2 == 0 else [(0, -1, 0), (0, 0, 1)]
        for j, w in enumerate(axes):
            w = np.array(w, float)
            W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
            th = Q[:, 2 * k + j]
            R = np.eye(3) + np.sin(th)[:, None, None] * W + (1 - np.cos(th))[:, None, None] * (W @ W)
            E = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
            E[:, :3, :3] = R
            E[:, :3, 3] = (np.eye(3) - R) @ qk
            T = T @ E
        if k > 0:
            pts.append(T[:, :3, :3] @ np.array([k * dl, 0, 0]) + T[:, :3, 3])
    pts.append(T[:, :3, :3] @ np.array([8 * dl, 0, 0]) + T[:, :3, 3])
    return np.stack(pts, axis=1)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    model = hrmplan.Hrm.paper()
    Q = np.random.default_rng(0).uniform(-1.5, 1.5, size=(n, 16))
    P = model.backbone(Q)
    assert np.allclose(numpy_poe_backbone(Q[:100]), P[:100], atol=1e-9)
    F_out = np.empty((n, 9, 4, 4))
    J_out = np.empty((n, 6, 16))
    rows = [
        ("backbone (N,16) -> (N,9,3)", lambda: model.backbone(Q)),
        ("tip_pose (N,16) -> (N,4,4)", lambda: model.tip_pose(Q)),
        ("frames (N,16) -> (N,9,4,4)", lambda: model.frames(Q)),
        ("space_jacobian (N,16) -> (N,6,16)", lambda: model.space_jacobian(Q)),
        ("body_jacobian (N,16) -> (N,6,16)", lambda: model.body_jacobian(Q)),
        ("frames, out= reused (N,9,4,4)", lambda: model.frames(Q, out=F_out)),
        ("space_jacobian, out= reused (N,6,16)", lambda: model.space_jacobian(Q, out=J_out)),
        ("joints_from_backbone (N,9,3) -> (N,16)", lambda: model.joints_from_backbone(P)),
        ("numpy-vectorised POE backbone (reference)", lambda: numpy_poe_backbone(Q)),
    ]
    print(f"hrmplan {hrmplan.__version__}, kernel {hrmplan.kinematics_isa()}, N = {n}")
    for name, f in rows:
        reps = 3 if "numpy" in name else 15
        w, c = median_ns_per_config(f, n, reps)
        print(f"  {name:45s} {w:9.1f} ns wall {c:9.1f} ns CPU per configuration")


if __name__ == "__main__":
    main()
