"""The real-time channel's two packets: the host's setpoint and the arm's state.

Both are little-endian, fixed-size, and end with a CRC-32 (``zlib.crc32``) of every byte
before it. A packet of the wrong size, magic, version or checksum is not a packet: the
decoders raise :class:`~puma_head.exceptions.BadInput` and the receiver treats it as lost.

**Setpoint** (host to arm, once per sample), 76 bytes:

====== ======= ====================================================================
offset type    field
====== ======= ====================================================================
0      4 bytes magic ``b"RCSP"``
4      u16     version (1)
6      u16     command: 1 HELLO (open the channel), 2 SETPOINT, 3 RELEASE (close it)
8      u32     sequence number (counts the host's samples from 0)
12     f64     time [s] of the sample on the host's clock (from the channel's start);
               in HELLO, the sample period [s] the host will keep
20     6 f64   the joint setpoint j1..j6 [rad] (the arm's own senses)
68     u32     (unused, 0)
72     u32     CRC-32 of bytes 0..71
====== ======= ====================================================================

**State** (arm to host, once per setpoint, and once for HELLO, whose answer carries the
joints whatever the feedback), 128 bytes:

====== ======= ====================================================================
offset type    field
====== ======= ====================================================================
0      4 bytes magic ``b"RCST"``
4      u16     version (1)
6      u16     flags: bit 0 powered, bit 1 held (the last setpoint was late, held),
               bit 2 feedback is joints (else a Loc)
8      u32     the sequence number of the setpoint this answers
12     u32     the arm's late samples in a row
16     u16     fault code (:data:`FAULTS`; 0 none)
18     u16     (unused, 0)
20     f64     time [s] on the arm's clock (from its start)
28     6 f64   feedback: T6's Loc (X, Y, Z [mm], O, A, T [deg]) in the arm's base frame,
               or the joints j1..j6 [rad]
76     6 f64   the joint torques the servos commanded [N m]
124    u32     CRC-32 of bytes 0..123
====== ======= ====================================================================
"""

from __future__ import annotations

import struct
import zlib
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from ..exceptions import BadInput

__all__ = [
    "FAULTS",
    "HELLO",
    "RELEASE",
    "SETPOINT",
    "Fault",
    "Setpoint",
    "State",
    "decode_setpoint",
    "decode_state",
    "encode_setpoint",
    "encode_state",
]

VERSION = 1
#: The setpoint's command: open the channel (its time field carries the period [s]).
HELLO = 1
#: The setpoint's command: a joint setpoint [rad] for one sample.
SETPOINT = 2
#: The setpoint's command: close the channel (the arm holds where it is).
RELEASE = 3
COMMANDS = (HELLO, SETPOINT, RELEASE)
POWERED, HELD, JOINTS = 1, 2, 4


class Fault(IntEnum):
    """The arm's fault codes (the state's ``fault`` field), after RCCL's checks.

    ``str(fault)`` is the arm's words for it (:data:`FAULTS`); no units.
    """

    NONE = 0
    ARM_POWER_OFF = 1
    JOINT_VELOCITY_LIMIT = 2
    MOTOR_CURRENT_LIMIT = 3
    JOINT_LIMIT = 4
    TOO_MANY_LATE_SAMPLES = 5
    SERVO_FAULT = 6
    NOT_UNDER_CONTROL = 7

    def __str__(self) -> str:
        return FAULTS[self]


#: The arm's fault codes and what each means (the emulator's words, after RCCL's checks).
FAULTS = {f.value: ("" if f is Fault.NONE else f.name.replace("_", " ")) for f in Fault}
_SP = struct.Struct("<4sHHId6dI")
_ST = struct.Struct("<4sHHIIHHd6d6d")
SETPOINT_SIZE = _SP.size + 4
STATE_SIZE = _ST.size + 4


class Setpoint(NamedTuple):
    """A decoded setpoint: ``command``, ``seq``, ``t`` [s], ``q`` (6,) [rad]."""

    command: int
    seq: int
    t: float
    q: np.ndarray


class State(NamedTuple):
    """A decoded state.

    Attributes:
        seq: the setpoint's sequence number it answers.
        t: [s] the arm's clock.
        powered: whether arm power is on.
        held: whether the arm held its last setpoint (one came late or not at all).
        late: the arm's late samples in a row.
        fault: the fault code (:data:`FAULTS`), 0 for none.
        joints: whether ``feedback`` is joints [rad] (else a Loc [mm, deg]).
        feedback: (6,) T6's Loc [mm, deg] in the arm's base frame, or joints [rad].
        torque: (6,) [N m] the servos' torques.
    """

    seq: int
    t: float
    powered: bool
    held: bool
    late: int
    fault: int
    joints: bool
    feedback: np.ndarray
    torque: np.ndarray


def _sealed(body: bytes) -> bytes:
    return body + struct.pack("<I", zlib.crc32(body))


def _opened(data: bytes, size: int, magic: bytes, what: str) -> bytes:
    if len(data) != size:
        raise BadInput(f"a {what} packet is {size} bytes, got {len(data)}")
    body, (crc,) = data[:-4], struct.unpack("<I", data[-4:])
    if body[:4] != magic:
        raise BadInput(f"not a {what} packet: magic {body[:4]!r}")
    if zlib.crc32(body) != crc:
        raise BadInput(f"a {what} packet with a bad checksum")
    return body


def encode_setpoint(command: int, seq: int, t: float, q: np.ndarray) -> bytes:
    """The setpoint packet: ``command`` (HELLO, SETPOINT, RELEASE), ``seq``, ``t`` [s], ``q`` [rad].

    Raises:
        BadInput: an unknown command, or q not six finite numbers.
    """
    if command not in COMMANDS:
        raise BadInput(f"unknown setpoint command {command}")
    qq = np.asarray(q, dtype=float).reshape(-1)
    if qq.shape != (6,) or not np.all(np.isfinite(qq)):
        raise BadInput(f"a setpoint is six finite joints [rad], got {qq!r}")
    return _sealed(_SP.pack(b"RCSP", VERSION, command, seq & 0xFFFFFFFF, float(t), *qq, 0))


def decode_setpoint(data: bytes) -> Setpoint:
    """Read a setpoint packet: its time [s] and joints (6,) [rad].

    Raises:
        BadInput: not one (size, magic, version, command, checksum, or a non-finite number).
    """
    body = _opened(data, SETPOINT_SIZE, b"RCSP", "setpoint")
    _, version, command, seq, t, *q, _ = _SP.unpack(body)
    if version != VERSION or command not in COMMANDS:
        raise BadInput(f"a setpoint of version {version}, command {command}")
    qa = np.array(q, dtype=float)
    if not (np.isfinite(t) and np.all(np.isfinite(qa))):
        raise BadInput("a setpoint with a number that is not finite")
    return Setpoint(command, seq, t, qa)


def encode_state(state: State) -> bytes:
    """The state packet of a :class:`State`: times [s], Loc [mm, deg] or joints [rad], [N m]."""
    flags = (POWERED if state.powered else 0) | (HELD if state.held else 0)
    flags |= JOINTS if state.joints else 0
    values = (
        state.seq & 0xFFFFFFFF, min(state.late, 0xFFFFFFFF), state.fault, 0, float(state.t),
    )  # fmt: skip
    fb = np.asarray(state.feedback, dtype=float)
    tq = np.asarray(state.torque, dtype=float)
    return _sealed(_ST.pack(b"RCST", VERSION, flags, *values, *fb, *tq))


def decode_state(data: bytes) -> State:
    """Read a state packet: time [s], Loc [mm, deg] or joints [rad], torques [N m].

    Raises:
        BadInput: not one (size, magic, version, fault code, checksum, a non-finite number).
    """
    body = _opened(data, STATE_SIZE, b"RCST", "state")
    fields = _ST.unpack(body)
    _, version, flags, seq, late, fault, _, t = fields[:8]
    feedback = np.array(fields[8:14], dtype=float)
    torque = np.array(fields[14:20], dtype=float)
    if version != VERSION or fault not in FAULTS:
        raise BadInput(f"a state of version {version}, fault {fault}")
    if not (np.isfinite(t) and np.all(np.isfinite(feedback)) and np.all(np.isfinite(torque))):
        raise BadInput("a state with a number that is not finite")
    return State(
        seq, t, bool(flags & POWERED), bool(flags & HELD), late, Fault(fault), bool(flags & JOINTS),
        feedback, torque,
    )  # fmt: skip
