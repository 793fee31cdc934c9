"""jamshear.analysis.offsets: which nominal phi - phi_c a snapped run belongs to."""

from __future__ import annotations

import numpy as np

from jamshear.analysis.offsets import assign_nominal


def test_assign_nominal_takes_the_nearest_run_per_group_within_the_tolerance():
    # two samples; sample 1 snapped 0.01 -> 0.0097 and holds a phi_c-scan run at 4e-4
    # beside its 5e-4; sample 2 sits on its nominals; 0.02 is no block's offset
    o = np.array([0.0097, 0.0097, 5e-4, 4e-4, 0.02, 0.01, 5e-4])
    seed = np.array([1, 1, 1, 1, 1, 2, 2])
    nominal = [5e-4, 1e-3, 1e-2]
    np.testing.assert_array_equal(
        assign_nominal(o, nominal, seed, 5e-4), [0.01, 0.01, 5e-4, 4e-4, 0.02, 0.01, 5e-4]
    )  # 4e-4 is not the nearest to 5e-4 in its sample, and 0.02 lies beyond the tolerance
    # no tolerance: exact matches only, nothing moves
    np.testing.assert_array_equal(assign_nominal(o, nominal, seed), o)
    # a run within the tolerance of two nominals goes to the nearer
    two = assign_nominal(np.array([8e-4]), [5e-4, 1e-3], None, 5e-4)
    np.testing.assert_array_equal(two, [1e-3])
