#!/usr/bin/env python3
"""The arm's model for bench.cpp, from its URDF with Pinocchio: the joints on the chain from the
root to TIP stay, every other one (a gripper's fingers) is locked at 0; the model is saved as
Pinocchio's text, with OUT.check holding RNEA at a fixed state, which bench.cpp must reproduce
before it times anything (so both sides time the same model).

    python3 export_model.py URDF TIP FRAME OUT.txt     (pip install pin cmeel-eigen==3.4.1)

FRAME is the tool frame whose Jacobian is timed (`panda_hand_tcp`: the project's Panda tool).
"""
import sys

import numpy as np
import pinocchio as pin


def main() -> None:
    urdf, tip, frame, out = sys.argv[1:5]
    full = pin.buildModelFromUrdf(urdf)
    keep, j = set(), full.frames[full.getFrameId(tip)].parentJoint
    while j > 0:
        keep.add(j)
        j = full.parents[j]
    locked = [j for j in range(1, full.njoints) if j not in keep]
    model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
    if not model.existFrame(frame):
        sys.exit(f"no frame {frame!r} in {urdf}")
    model.saveToText(out)
    k = np.arange(model.nv, dtype=float)
    q, v, a = 0.1 + 0.05 * k, 0.2 - 0.03 * k, 0.3 + 0.02 * k
    tau = pin.rnea(model, model.createData(), q, v, a)
    with open(out + ".check", "w") as f:
        f.write(frame + "\n" + " ".join(repr(float(x)) for x in tau) + "\n")
    print(f"{out}: nv = {model.nv}, {len(locked)} joints locked, tool frame {frame}")


if __name__ == "__main__":
    main()
