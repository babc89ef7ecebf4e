"""Pinocchio as a benchmark anchor for hrmplan's kinematics, measured in the same run.

    .venv/bin/python bench/bench_pinocchio.py [N]

Loads the bundled arm's URDF (`Hrm.to_urdf()`) into Pinocchio (the `pin` package of the test
extra) and times, for the same N (default 10,000) seeded configurations, the backbone (9 points),
the tip pose and the tip's space Jacobian: hrmplan's batched calls (one call for N
configurations) beside Pinocchio from Python (a loop over configurations, which is how Pinocchio's
Python API is used; its C++ per call is also shown by timing the loop's Pinocchio calls alone).
Before timing, it checks that both agree (1e-12 relative). Medians of repetitions, in ns per
configuration, wall and the calling thread's CPU time (the better measure on a shared machine).
"""

import sys

import numpy as np
import pinocchio as pin

import hrmplan
from bench_python_kinematics import median_ns_per_config as median_ns  # same directory


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    arm = hrmplan.Hrm.paper()
    model = pin.buildModelFromXML(arm.to_urdf(scale=1.0))  # model units (mm): no rescaling
    data = model.createData()
    frames = [model.getFrameId(f"link_{k}") for k in range(arm.universal_joints)] + [model.getFrameId("tip")]
    tip = frames[-1]
    Q = np.random.default_rng(0).uniform(-arm.joint_limit, arm.joint_limit, (n, arm.num_joints))

    def pin_backbone():
        out = np.empty((n, len(frames), 3))
        for c in range(n):
            pin.framesForwardKinematics(model, data, Q[c])
            for i, f in enumerate(frames):
                out[c, i] = data.oMf[f].translation
        return out

    def pin_tip_pose():
        out = np.empty((n, 4, 4))
        for c in range(n):
            pin.framesForwardKinematics(model, data, Q[c])
            out[c] = data.oMf[tip].homogeneous
        return out

    def pin_fk_only():
        for c in range(n):
            pin.framesForwardKinematics(model, data, Q[c])

    def pin_jacobian():
        out = np.empty((n, 6, arm.num_joints))
        for c in range(n):
            out[c] = pin.computeFrameJacobian(model, data, Q[c], tip, pin.ReferenceFrame.WORLD)
        return out

    m = min(n, 1000)
    scale = arm.link_length * arm.universal_joints
    assert np.abs(pin_backbone()[:m] - arm.backbone(Q[:m])).max() < 1e-12 * scale
    assert np.abs(pin_tip_pose()[:m] - arm.tip_pose(Q[:m])).max() < 1e-12 * scale
    assert np.abs(pin_jacobian()[:m] - arm.space_jacobian(Q[:m])).max() < 1e-12 * scale

    rows = [
        ("backbone", lambda: arm.backbone(Q), pin_backbone),
        ("tip_pose", lambda: arm.tip_pose(Q), pin_tip_pose),
        ("space_jacobian (tip, [v; omega] at B's origin)", lambda: arm.space_jacobian(Q), pin_jacobian),
        ("FK only (framesForwardKinematics, results not read)", None, pin_fk_only),
    ]
    print(f"hrmplan {hrmplan.__version__} (kernel {hrmplan.kinematics_isa()}), pinocchio {pin.__version__}, "
          f"N = {n}, ns per configuration (median; wall / thread CPU)")
    print(f"| call | hrmplan batch wall | CPU | Pinocchio loop wall | CPU | CPU ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, ours, theirs in rows:
        pw, pc = median_ns(theirs, n, 5)
        if ours is None:
            print(f"| {name} | | | {pw:.0f} | {pc:.0f} | |")
            continue
        hw, hc = median_ns(ours, n, 15)
        print(f"| {name} | {hw:.1f} | {hc:.1f} | {pw:.0f} | {pc:.0f} | {pc / hc:.0f}x |")


if __name__ == "__main__":
    main()
