"""Optional compiled kernels (numba) for the big batches; numpy stays the reference.

One family a module: VAL's records (:mod:`.records`), the camera and the two eyes
(:mod:`.stereo`), the closed-form IK (:mod:`.ik`), the gaze tracker's filter bank
(:mod:`.bank`), the friction of the dynamics (:mod:`.dynamics`) and a path's checks and
samples (:mod:`.path`); numba itself, its import and how a kernel is compiled, in :mod:`.jit`
alone. Each kernel is a plain Python function (the twin that runs without numba) and mirrors
a numpy path in ``records``, ``camera``, ``stereo``, ``ik``, ``control``, ``straight``,
``motion`` or ``collision`` that it must agree with to rounding (tests/test_kernels.py); the
capsules' bounds of the path check are held to coal's own capsules instead. The batch kernels
are used only for batches of at least :data:`MIN_BATCH` when numba is installed
(``pip install -e '.[fast]'`` in a checkout) and ``PUMA_HEAD_NUMBA`` is not ``0``, each in a
serial and a parallel twin (:data:`PARALLEL_MIN`); the per-call kernels (:data:`friction`,
:data:`ik_one`, :data:`branch`, :data:`branch_line`, :data:`bank` and the path's) once numba
is already imported. ``import puma_head`` never pays for numba.
"""

from __future__ import annotations

from .bank import bank
from .dynamics import friction
from .ik import IK_BLOCK, branch, branch_line, ik, ik_one
from .jit import (
    COMPILE_NOTICE,
    MIN_BATCH,
    PARALLEL_MIN,
    compiled,
    enabled,
    have_numba,
    twins_of,
    warm_per_call,
)
from .path import (
    CAPSULE_SLACK_M,
    branch_samples,
    capsule_advance,
    capsule_bounds,
    first_unproved,
    grid_checks,
    grid_ratios,
    joint_line,
    path_travel,
    profile_samples,
    unwrap,
)
from .records import loc_from_matrix, matrix_from_loc, oat_rows
from .stereo import project, triangulate

__all__ = [
    "CAPSULE_SLACK_M",
    "COMPILE_NOTICE",
    "IK_BLOCK",
    "MIN_BATCH",
    "PARALLEL_MIN",
    "bank",
    "branch",
    "branch_line",
    "branch_samples",
    "capsule_advance",
    "capsule_bounds",
    "compiled",
    "enabled",
    "first_unproved",
    "friction",
    "grid_checks",
    "grid_ratios",
    "have_numba",
    "ik",
    "ik_one",
    "joint_line",
    "loc_from_matrix",
    "matrix_from_loc",
    "oat_rows",
    "path_travel",
    "profile_samples",
    "project",
    "triangulate",
    "twins_of",
    "unwrap",
    "warm_per_call",
]
