"""Every error puma-head raises on purpose.

All derive from :class:`PumaHeadError`. Bad arguments (a wrong shape, NaN or inf, a matrix that
is not rigid, an unknown name) raise a subclass of :class:`BadInput`, which is also a
:class:`ValueError`. Geometry that has no answer raises a subclass with its own name.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

__all__ = [
    "BadInput",
    "BehindCamera",
    "CannotAim",
    "ControllerLost",
    "ControllerMismatch",
    "ControllerOutOfSync",
    "ControllerRefused",
    "FrameNotFound",
    "MissingExtra",
    "NotRigid",
    "OutsideLimits",
    "ParallelRays",
    "PumaHeadError",
    "SelfCollision",
    "SingularityWarning",
    "Unreachable",
    "ValError",
    "ValSyntaxError",
]


def _rebuilt(
    cls: type, message: str, fields: dict[str, Any], cause: BaseException | None = None
) -> PumaHeadError:
    """An error of ``cls`` with this message, these attributes and cause (unpickling)."""
    err: PumaHeadError = Exception.__new__(cls)
    Exception.__init__(err, message)
    err.__dict__.update(fields)
    err.__cause__ = cause
    return err


class PumaHeadError(Exception):
    """Base class of every error raised on purpose by puma-head.

    Every one pickles with its message and its attributes (an error raised in the real-time
    channel's process reaches the user's as it was), whatever its constructor takes.
    """

    def __reduce__(self) -> tuple[Any, ...]:
        cause = self.__cause__ if isinstance(self.__cause__, PumaHeadError) else None
        return (_rebuilt, (type(self), str(self), dict(self.__dict__), cause))


class BadInput(PumaHeadError, ValueError):
    """An argument has the wrong shape, type or value (NaN, inf, out of range)."""


class MissingExtra(PumaHeadError, ImportError):
    """A capability needs an optional dependency that is not installed.

    Attributes:
        module: the module that could not be imported, e.g. ``"mujoco"``.
        extra: the extra that installs it, e.g. ``"sim"``.
    """

    def __init__(self, what: str, module: str, extra: str) -> None:
        self.module, self.extra = module, extra
        super().__init__(
            f"{what} needs {module}, in puma-head's [{extra}] extra: in this venv, "
            f"pip install {' '.join(_extra_requirements(extra)) or module} "
            f"(in a checkout, pip install -e '.[{extra}]' does the same)"
        )


def _extra_requirements(extra: str) -> list[str]:
    """The requirements of one of puma-head's extras, as the installed package declares them.

    They are what ``pip install`` needs in any venv: puma-head is not on PyPI, so
    ``pip install 'puma-head[sim]'`` finds nothing; from a wheel or a checkout alike, the
    packages themselves install. Empty if the package's metadata cannot be read.
    """
    from importlib import metadata

    try:
        declared = metadata.requires("puma-head") or []
    except metadata.PackageNotFoundError:  # pragma: no cover - run from a bare source tree
        return []
    out = []
    for req in declared:
        spec, _, marker = req.partition(";")
        if f'extra == "{extra}"' in marker.replace("'", '"'):
            out.append(f"'{spec.strip()}'")
    return sorted(out)


class NotRigid(BadInput):
    """A matrix that should be a rigid transform is not one.

    Attributes:
        error: The measured error, e.g. max |R^T R - I| or |det R - 1|.
    """

    def __init__(self, message: str, error: float) -> None:
        super().__init__(message)
        self.error = error


class FrameNotFound(BadInput, KeyError):
    """A frame name the model does not have.

    Attributes:
        name: The name asked for.
        frames: The valid names.
    """

    def __init__(self, name: str, frames: Sequence[str]) -> None:
        self.name = name
        self.frames = list(frames)
        super().__init__(f"frame {name!r} not found; valid frames: {', '.join(self.frames)}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


class OutsideLimits(BadInput):
    """Joint or head angles outside the model's limits.

    Attributes:
        joints: The names of the offending joints.
        joint: The first offending arm joint, 1..6 (VAL's ``*JOINT n LIMIT STOP*``), or
            None when none of the arm's is (a head angle) or it is not known.
    """

    def __init__(
        self, message: str, joints: Iterable[str] = (), *, joint: int | None = None
    ) -> None:
        super().__init__(message)
        self.joints = list(joints)
        self.joint = joint


class Unreachable(PumaHeadError):
    """No joint solution reaches a location.

    Attributes:
        loc: The location asked for.
        reason: Why: ``"out of reach"``, ``"outside joint limits"`` or
            ``"configuration not available"``; for a path (``motion.moves``) also
            ``"configuration change"``.
        fraction: For a path, the first fraction of it, in [0, 1], that cannot be passed;
            else None.
        detail: What exactly failed, e.g. which joint leaves its limits ("" if nothing more).
        joint: For ``"outside joint limits"``, the arm joint that leaves them, 1..6, where one
            is known; else None.
    """

    def __init__(
        self,
        loc: object,
        reason: str,
        detail: str = "",
        *,
        fraction: float | None = None,
        joint: int | None = None,
    ) -> None:
        self.loc = loc
        self.reason = reason
        self.fraction = fraction
        self.detail = detail
        self.joint = joint
        msg = f"unreachable location {loc}: {reason}"
        super().__init__(msg + (f" ({detail})" if detail else ""))


class CannotAim(PumaHeadError):
    """The cameras cannot be aimed at a point.

    Attributes:
        point: The point(s) asked for.
        reason: Why, e.g. "within |ALT_OFFSET| of the pitch axis".
    """

    def __init__(self, point: object, reason: str) -> None:
        self.point = point
        self.reason = reason
        super().__init__(f"cannot aim at {point}: {reason}")


class BehindCamera(PumaHeadError):
    """A point lies at or behind a camera's lens plane (z <= 1e-6 mm in the camera frame).

    Attributes:
        indices: The indices of the offending points in the batch.
    """

    def __init__(self, message: str, indices: Iterable[int] = ()) -> None:
        super().__init__(message)
        self.indices = [int(i) for i in indices]


class ParallelRays(PumaHeadError):
    """Two viewing rays are parallel or nearly so: depth is undetermined.

    Attributes:
        indices: The indices of the offending pairs in the batch.
    """

    def __init__(self, message: str, indices: Iterable[int] = ()) -> None:
        super().__init__(message)
        self.indices = [int(i) for i in indices]


class SelfCollision(PumaHeadError):
    """A configuration in which the robot strikes itself.

    Attributes:
        pairs: The colliding ``(link_a, link_b)`` pairs.
    """

    def __init__(self, pairs: Iterable[tuple[str, str]], where: str = "") -> None:
        self.pairs = [tuple(p) for p in pairs]
        text = ", ".join(f"{a} with {b}" for a, b in self.pairs)
        super().__init__(f"self-collision{' ' + where if where else ''}: {text}")


class ControllerOutOfSync(PumaHeadError):
    """A controller refused a move, and then refused the way back to where the rig was.

    The rig keeps the state it had before the move; the message says where the arm was last
    sent, which is where the controller may now be.
    """


class ValError(PumaHeadError):
    """A VAL program or monitor command stopped on an error, with VAL's own message.

    Attributes:
        message: VAL's text, e.g. ``"*LOCATION OUT OF RANGE*"``.
        line: the line of the program text (1-based), or None for a monitor command.
        program: the program's name, or None.
        instruction: the instruction's text as listed, or "".
        detail: what exactly failed, in our words ("" if nothing more).
        step: the step as LISTP numbers it (1-based, within ``program``), or None. It is the
            same whether the program was typed in EDIT, loaded, or stored and loaded again;
            ``line`` is the text's line, which is not.
    """

    def __init__(
        self,
        message: str,
        *,
        line: int | None = None,
        program: str | None = None,
        instruction: str = "",
        detail: str = "",
        step: int | None = None,
    ) -> None:
        self.message, self.line, self.program = message, line, program
        self.instruction, self.detail, self.step = instruction, detail, step
        what = f" ({instruction})" if instruction else ""
        super().__init__(f"{message}{self._where()}{what}" + (f": {detail}" if detail else ""))

    def _where(self, column: int | None = None) -> str:
        col = f", column {column}" if column is not None else ""
        of = f" of {self.program}" if self.program else ""
        if self.step is not None:
            line = f" (line {self.line}{col})" if self.line is not None else ""
            return f" at step {self.step}{of}{line}"
        if self.line is not None:
            return f" at line {self.line}{col}{of}"
        return ""


class ValSyntaxError(ValError, BadInput):
    """VAL text that does not parse: VAL's message, the line and the column (both 1-based).

    Attributes:
        column: where on the line the parser stopped.
    """

    def __init__(
        self,
        message: str,
        *,
        line: int,
        column: int,
        instruction: str = "",
        program: str | None = None,
        detail: str = "",
        step: int | None = None,
    ) -> None:
        self.column = column
        super().__init__(
            message, line=line, program=program, instruction=instruction, detail=detail,
            step=step,
        )  # fmt: skip
        self.args = (f"{message}{self._where(column)}"
                     + (f" ({instruction})" if instruction else "")
                     + (f": {detail}" if detail else ""),)  # fmt: skip

    def __str__(self) -> str:
        return str(self.args[0])


class ControllerRefused(PumaHeadError):
    """The controller said no: VAL's own message (e.g. ``*JOINT 3 LIMIT STOP*``).

    Attributes:
        command: the line that was sent.
        message: the controller's text.
    """

    def __init__(self, command: str, message: str) -> None:
        self.command, self.message = command, message
        super().__init__(f"the controller refused {command!r}: {message}")


class ControllerMismatch(PumaHeadError):
    """The controller's WHERE does not fit the rig's arm, TOOL or zeros: nothing was sent.

    The rig's forward kinematics of the joints WHERE prints, with the TOOL the rig holds,
    must give the location WHERE prints, to its printed precision.

    Attributes:
        loc: the :class:`~puma_head.val.Loc` WHERE printed [mm, deg].
        predicted: the Loc the rig computes from WHERE's joints [mm, deg].
        fits: the arm presets whose kinematics give WHERE's Loc from its joints, with the
            rig's TOOL (empty if none does: another TOOL, or other zeros).
    """

    def __init__(self, loc: Any, predicted: Any, fits: Sequence[str], off: str) -> None:
        self.loc, self.predicted, self.fits = loc, predicted, tuple(fits)
        hint = (
            f"the controller's arm looks like {', '.join(self.fits)}: Rig(arm=...) with it"
            if self.fits
            else "no arm preset fits with this TOOL: the controller's TOOL or zeros differ"
        )
        super().__init__(
            f"the controller's WHERE does not fit the rig: it prints {loc}, the rig's arm puts "
            f"those joints at {predicted} ({off}); {hint}. Nothing was sent"
        )


class ControllerLost(PumaHeadError):
    """The line to the controller, or its replies, were lost: what the arm did is not known.

    A timeout, a hang-up, a garbled echo or a reply that cannot be read.

    Attributes:
        command: the line that was sent (or "" for the connection itself).
    """

    def __init__(self, command: str, why: str) -> None:
        self.command = command
        super().__init__(f"lost the controller{f' after {command!r}' if command else ''}: {why}")


class SingularityWarning(UserWarning):
    """The arm is near a wrist, elbow or shoulder singularity."""
