"""VAL locations: Loc <-> matrix, the singularity, TOOL offsets, Loc_To_FLANGE (TR 259 §7, §9).

Run: python examples/02_val_locations.py
"""

import numpy as np

from puma_head import (
    FLANGE_TOOL,
    NULLTOOL,
    Loc,
    Robot,
    flange_from_loc,
    loc_from_matrix,
    matrix_from_loc,
)


def main() -> None:
    init = Loc.parse("TRANS(650, 190.13, 975, 90, -90, 0)")
    print("INIT:", init, "\n", np.round(matrix_from_loc(init), 6))
    print("NULLTOOL is the identity:", np.allclose(matrix_from_loc(NULLTOOL), np.eye(4)))
    print("FLANGE_TOOL is Rx(-90):\n", np.round(matrix_from_loc(FLANGE_TOOL), 6))

    loc = Loc(400, 300, 800, 30, 45, -60)
    T = matrix_from_loc(loc)
    print(f"\n{loc} -> matrix -> {loc_from_matrix(T)}")
    near_singular = matrix_from_loc((0, 0, 0, 10, 90 - 1e-10, 25))
    back = loc_from_matrix(near_singular)
    print(
        f"near A = 90: {back}; round trip error "
        f"{np.abs(matrix_from_loc(back) - near_singular).max():.1e}"
    )

    # a stack of a million records, no Python loop
    rng = np.random.default_rng(0)
    many = np.column_stack(
        [rng.uniform(-1000, 1000, (1_000_000, 3)), rng.uniform(-180, 180, (1_000_000, 3))]
    )
    M = matrix_from_loc(many)
    print(f"\n1M Locs -> {M.shape} matrices -> {loc_from_matrix(M).shape} Locs")

    # what the lab's controller gave: only the Loc. FLANGE from it, with no joint angles:
    robot = Robot("puma761")
    q = np.radians([10, -30, 60, 5, 20, 0])
    reported = robot.loc(q)
    T_lab_flange = flange_from_loc(reported)
    print(
        f"\nVAL reports {reported}; Loc_To_FLANGE agrees with the model: "
        f"{np.allclose(T_lab_flange, robot.placement('flange', q))}"
    )
    tool = Loc(0, 0, 100, 90, -90, 0)  # 100 mm beyond the flange, along T6's z
    print(f"with TOOL {tool}: Loc = {robot.loc(q, tool)}")


if __name__ == "__main__":
    main()
