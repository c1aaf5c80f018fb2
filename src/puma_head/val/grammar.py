"""VAL's grammar as one table: every instruction and monitor command, its syntax and source.

:data:`INSTRUCTIONS` (and :data:`MONITOR_COMMANDS`) give each entry's syntax, meaning and
source. ``docs/val.md`` prints the same table, and a test holds the two together. The sources
are Unimation's *User's Guide to VAL* (398H2A, version 12, June 1980), the 1977-1979 VAL drafts
kept in the Stanford AI Lab's archive, and, where the lab's later controller differs, VAL II
(real variables and expressions, ``TRANS(...)``, ``#PPOINT(...)``, structured IF). Where they
are silent, the choice is ours and ``docs/val.md`` says so.

Units are VAL's in the text: millimetres and degrees (locations, DRAW, APPRO and DEPART
distances, DRIVE's change, trigonometric functions), percent (SPEED) and seconds (DELAY).
"""

from __future__ import annotations

from typing import NamedTuple

from ..exceptions import ValError
from ..records import JntAng

__all__ = [
    "EDITOR_COMMANDS",
    "FULL_WORDS",
    "INPUT_SAMPLE_S",
    "INSTRUCTIONS",
    "INT_RANGE",
    "MAX_DEPTH",
    "MESSAGES",
    "MONITOR_COMMANDS",
    "MOVES_THE_ARM",
    "NEST",
    "READY",
    "SOURCES",
    "SPEED_CAP",
    "SPEED_RANGE",
    "WAIT_LIMIT_S",
    "Instruction",
    "instruction_table",
    "speed_percent",
]


# ----------------------------------------------------------------------------- the table
#: Short names of the sources, as the tables cite them (:func:`instruction_table` lists them).
SOURCES = {
    "UG80": "User's Guide to VAL, 398H2A, version 12 (Unimation, June 1980)",
    "SAIL79": "VAL - The Unimation Robot Control System (drafts of 1977-1979, SAIL archive)",
    "VAL II": "VAL II, Unimation's later controller language (reals, TRANS, #PPOINT, IF blocks)",
    "summary": "a VAL command summary (secondary: a one-page list of words and ranges)",
    "ours": "not in the sources: our choice, said so in docs/val.md",
}


class Instruction(NamedTuple):
    """One VAL instruction or monitor command: its syntax, its meaning and where it is from.

    No units of its own: the syntax says them (mm, deg, percent, s).
    """

    name: str
    syntax: str
    group: str
    meaning: str
    source: str


def _table(rows: str) -> dict[str, Instruction]:
    out = {}
    for row in rows.strip().splitlines():
        name, syntax, group, meaning, source = (c.strip() for c in row.split("|"))
        out[name] = Instruction(name, syntax, group, meaning, source)
    return out


#: Every program instruction (DO runs any of them at the monitor).
INSTRUCTIONS = _table("""
MOVE | MOVE loc | motion | joint-interpolated motion to loc, keeping the arm's configuration unless a configuration word asks otherwise | UG80, SAIL79
MOVES | MOVES loc | motion | TOOL on a straight line to loc (orientation on the slerp), configuration unchanged | UG80, SAIL79
MOVET | MOVET loc, opening | motion | MOVE, with a servo hand's opening [mm] set as it starts | UG80
MOVEST | MOVEST loc, opening | motion | MOVES, with a servo hand's opening [mm] set as it starts | UG80
APPRO | APPRO loc, dist | motion | joint motion to dist [mm] back along loc's own TOOL z (negative: beyond it) | UG80, SAIL79
APPROS | APPROS loc, dist | motion | APPRO on a straight line | UG80
DEPART | DEPART dist | motion | joint motion dist [mm] back along the TOOL's z from where the arm is | UG80, SAIL79
DEPARTS | DEPARTS dist | motion | DEPART on a straight line | UG80
DRAW | DRAW [dx], [dy], [dz] | motion | straight line by dx, dy, dz [mm] along LAB's (BASE's) axes; a blank is 0 | UG80, SAIL79
DRIVE | DRIVE joint, change [, speed] | motion | turn one joint by change [deg] at speed [percent of the monitor's] | UG80, SAIL79
READY | READY | motion | joint motion to VAL's READY precision point #PPOINT(0, -90, 90, 0, 0, 0) | UG80
NEST | NEST | motion | joint motion to the nest: JntAng = 0 here (the lab's INIT on the 761) | UG80, ours
ALIGN | ALIGN | motion | turn the TOOL (not move it) until its z lies on the nearest LAB axis | UG80
OPEN | OPEN [opening] | hand | open the hand as the next motion starts | UG80, SAIL79
OPENI | OPENI [opening] | hand | open the hand now | UG80, SAIL79
CLOSE | CLOSE [opening] | hand | close the hand as the next motion starts | UG80, SAIL79
CLOSEI | CLOSEI [opening] | hand | close the hand now | UG80, SAIL79
GRASP | GRASP opening [, label] | hand | close now; if it closes to less than opening [mm], go to label (no part is ever held here, so it goes) | UG80
RELAX | RELAX | hand | turn the hand's valves off (limp) | UG80
LEFTY | LEFTY | configuration | the next joint motion to a location takes a LEFTY solution | UG80, SAIL79
RIGHTY | RIGHTY | configuration | ... a RIGHTY solution | UG80, SAIL79
ABOVE | ABOVE | configuration | ... elbow ABOVE | UG80, SAIL79
BELOW | BELOW | configuration | ... elbow BELOW | UG80, SAIL79
FLIP | FLIP | configuration | ... wrist FLIP (J5 < 0) | UG80, SAIL79
NOFLIP | NOFLIP | configuration | ... wrist NOFLIP (J5 >= 0) | UG80, SAIL79
SET | SET name = expr | location | assign a location, precision point or (VAL II) real | UG80, VAL II
HERE | HERE name | location | name (or #name) = where the arm is now | UG80, SAIL79
SHIFT | SHIFT name BY [dx], [dy], [dz] | location | add dx, dy, dz [mm] to name's X, Y, Z (LAB's axes) | SAIL79, UG80
INVERSE | INVERSE name = loc | location | name = the inverse transformation of loc | UG80
FRAME | FRAME name = o, x, y [, p] | location | name = the frame with X from o toward x, Y toward y in their plane, origin at p (default o) | UG80, VAL II
TOOL | TOOL [loc] | location | set the TOOL transform (no argument: NULLTOOL) | UG80, SAIL79
BASE | BASE [dx], [dy], [dz], [rz] | location | set the base: the Puma's base in LAB, [mm] and a turn about Z [deg] | UG80
SETI | SETI name = expr | value | integer assignment (-32768 to 32767), truncated toward zero | UG80, SAIL79
TYPEI | TYPEI name | value | print name = its value | UG80, SAIL79
GOTO | GOTO label | control | go to the statement with that label | UG80, SAIL79
IF | IF expr THEN label, or IF expr THEN ... [ELSE ...] END | control | branch when expr is true (nonzero); EQ NE LT GT LE GE, == <> < > <= >=, AND OR NOT | UG80, VAL II
ELSE | ELSE | control | the other branch of an IF block | VAL II
END | END | control | the end of an IF block | VAL II
GOSUB | GOSUB program | control | run program as a subroutine | UG80, SAIL79
RETURN | RETURN | control | back from a subroutine (in the main program: its end) | UG80, SAIL79
PAUSE | PAUSE [text] | control | print text and stop; PROCEED goes on | UG80, SAIL79
STOP | STOP | control | end this cycle (EXECUTE's loop count goes on) | UG80, SAIL79
HALT | HALT | control | end the run, whatever cycles are left | UG80, VAL II
DELAY | DELAY seconds | control | wait, the arm still [s] | VAL II
SIGNAL | SIGNAL chan [, chan ...] | signal | output channels on (positive) or off (negative) | UG80, SAIL79
IFSIG | IFSIG chan [, chan ...] THEN label | signal | go to label if every channel is in its state | UG80, SAIL79
WAIT | WAIT chan | signal | wait until the input channel is on (positive) or off (negative) | UG80, SAIL79
REACT | REACT chan, program [, ALWAYS] | signal | when chan goes to its state, GOSUB program after the current instruction; once, or with ALWAYS every time | UG80
REACTI | REACTI chan, program | signal | the same, stopping the arm at once (a motion is cut where the signal came) | UG80
IGNORE | IGNORE chan | signal | stop watching chan | UG80
SPEED | SPEED expr [ALWAYS] | misc | the next motion's speed [percent of the monitor's, 0.01 to 327.67]; ALWAYS: every motion's | UG80, SAIL79, summary
TYPE | TYPE text, or TYPE "text", expr, ... | misc | print a line | UG80, VAL II
PROMPT | PROMPT "text", name [, name ...] | misc | print text and read numbers into names (Run: from answers) | VAL II
COMMENT | COMMENT text | misc | a remark; ; starts one anywhere outside quotes | UG80, VAL II
REMARK | REMARK text | misc | a remark (VAL I's word) | UG80
""")

#: The monitor's own commands (and any instruction above, through DO).
MONITOR_COMMANDS = _table("""
DO | DO instruction | program control | run one instruction now | UG80, SAIL79
EXECUTE | EXECUTE [program] [, cycles] | program control | run a program cycles times (-1: until HALT or the step limit) | UG80, SAIL79
PROCEED | PROCEED | program control | go on after PAUSE | UG80, SAIL79
HERE | HERE name | locations | name = where the arm is; prints it | UG80, SAIL79
WHERE | WHERE | locations | print the TOOL location, the hand and the joints | UG80, SAIL79
TEACH | TEACH name | locations | record a series of locations name1, name2, ...: each RECORD of the pendant (R, or monitor.pendant.record()) stores where the arm is; the pendant jogs it meanwhile (WORLD, TOOL, JOINT); an empty line ends | UG80, ours
POINT | POINT name [= loc] | locations | set name (from loc), print it and ask CHANGE?; a line of values changes it, an empty line ends | UG80
LISTL | LISTL [name, ...] | listing | list locations as X/JT1 ... T/JT6 | UG80, SAIL79
LISTP | LISTP [program, ...] | listing | list programs | UG80, SAIL79
EDIT | EDIT program | editing | type a program line by line; E ends | UG80, SAIL79
DELETEL | DELETEL name [, name ...] | editing | forget locations | UG80
DELETEP | DELETEP program [, program ...] | editing | forget programs | UG80
STORE | STORE file [= program, ...] | storage | write file.PG (the programs) and file.LC (every location) | UG80, SAIL79
STOREP | STOREP file [= program, ...] | storage | write file.PG only | UG80
STOREL | STOREL file [= name, ...] | storage | write file.LC only | UG80
LOAD | LOAD file | storage | read file.PG and file.LC (what exists) | UG80, SAIL79
SPEED | SPEED percent | status | the monitor speed, 0.01 to 327.67 percent; a motion's speed is monitor x program / 100, at most 100 | UG80, SAIL79, summary
TOOL | TOOL [loc] | locations | set the TOOL transform | UG80
BASE | BASE [dx], [dy], [dz], [rz] | locations | set the base [mm, deg] | UG80
READY | READY | motion | DO READY | UG80
ZERO | ZERO | editing | forget every program, location and variable (after ARE YOU SURE (Y/N)?) | UG80, SAIL79
STATUS | STATUS | status | the program, its state, speeds, cycles left and step | UG80, SAIL79
ABORT | ABORT | program control | stop the running program after the step in progress (Ctrl-C at the terminal); on a console, ABORT is sent too | UG80, SAIL79
NEXT | NEXT | program control | run one step of the stopped program, then stop again | UG80
RETRY | RETRY | program control | run again the step that stopped the program (an error's, or the one ABORT let finish), then go on | UG80
LOADP | LOADP file | storage | read file.PG only | UG80
LOADL | LOADL file | storage | read file.LC only | UG80
LISTF | LISTF | storage | list the directory's .PG and .LC files | UG80
DIRECTORY | DIRECTORY | storage | the same, VAL II's word | VAL II
DELETE | DELETE file | storage | delete file.PG and file.LC (after ARE YOU SURE (Y/N)?; only Y is yes) | SAIL79
FORMAT | FORMAT | storage | prepare the disk, here the monitor's folder: make it, and remove every VAL file (.PG, .LC) in it, never another file (after ARE YOU SURE (Y/N)?) | SAIL79
ERASE | ERASE | storage | wipe the disk: remove every VAL file (.PG, .LC) of the folder, never another file (after ARE YOU SURE (Y/N)?); VAL I's ERASE, not VAL II's | SAIL79
COMPRESS | COMPRESS | storage | reclaim a floppy's free space; a folder has none to reclaim: nothing changes | SAIL79, ours
FREE | FREE | status | what memory holds: programs, steps, locations, variables (no fixed size here) | UG80, ours
ENABL | ENABL switch | status | turn a system switch on: MESSAGES (TYPE prints); CP is not available | UG80
DISABL | DISABL switch | status | turn a switch off (DISABL MESSAGES: TYPE prints nothing) | UG80
CALIB | CALIB | status | calibrate the arm (after ARE YOU SURE (Y/N)?): on a console CALIB is sent and the arm moves to its index pulses, then the rig syncs; the simulated arm needs none and does not move | UG80, SAIL79
DONE | DONE | status | end the session, as EXIT | SAIL79
EXIT | EXIT | status | end the session, naming every program and location not stored; taken only in full (EX is EXECUTE) | ours
""")

#: Monitor words taken only when typed in full, and left out of others' abbreviations.
FULL_WORDS = frozenset({"EXIT", "DONE"})

#: The editor's commands (EDIT's mode): a one-letter word is always one of these.
EDITOR_COMMANDS = _table("""
C | C program [, step] | editing | keep this program and edit another, from step (default 1) | UG80
D | D [n] | editing | delete n steps (default 1) from the one shown | UG80
E | E | editing | keep the program (checked whole) and leave the editor | UG80, SAIL79
I | I | editing | insert what is typed before the step shown, until an empty line | UG80
L | L | editing | leave the step as it is and go back one | UG80
P | P [n] | editing | print n steps (default 1) from the one shown; the pointer stays | UG80, ours
R | R | editing | replace: what is typed replaces the step shown (EDIT starts so) | UG80, ours
S | S [n] | editing | go to step n (default 1) | UG80
T | T name | editing | teach: an empty line (the pendant's RECORD) sets nameK to where the arm is and inserts MOVE nameK; a motion typed moves the arm | UG80, ours
""")

#: VAL's messages, by what went wrong. Their wording is VAL's style (capitals between
#: asterisks); docs/val.md says which are the sources' and which are ours.
MESSAGES = {
    "unknown": "*UNKNOWN INSTRUCTION*",
    "ambiguous": "*AMBIGUOUS NAME*",
    "argument": "*INVALID ARGUMENT*",
    "missing": "*MISSING ARGUMENT*",
    "label": "*UNDEFINED LABEL*",
    "duplicate label": "*DUPLICATE LABEL*",
    "block": "*UNMATCHED IF BLOCK*",
    "reach": "*LOCATION OUT OF RANGE*",
    "limit": "*JOINT {n} LIMIT STOP*",
    "configuration": "*CONFIGURATION NOT AVAILABLE*",
    "straight": "*CAN'T CHANGE CONFIGURATION IN STRAIGHT LINE*",
    "collision": "*SELF-COLLISION*",
    "undefined": "*UNDEFINED VALUE*",
    "value": "*ILLEGAL VALUE*",
    "program": "*UNDEFINED PROGRAM*",
    "return": "*ILLEGAL RETURN*",
    "nesting": "*SUBROUTINES NESTED TOO DEEPLY*",
    "steps": "*STEP LIMIT REACHED*",
    "wait": "*WAIT TIMED OUT*",
    "input": "*NO INPUT*",
    "controller": "*CONTROLLER REFUSED*",
    "lost": "*CONTROLLER LOST*",
    "sync": "*CONTROLLER OUT OF SYNC*",
    "file": "*FILE NOT FOUND*",
    "file error": "*FILE ERROR*",
}

#: Subroutine calls (GOSUB and reactions) nested deeper than this stop the run.
MAX_DEPTH = 100
#: [s] A WAIT that no input can end within this much simulated time stops the run.
WAIT_LIMIT_S = 3600.0
#: [s] How often a callable ``inputs`` is sampled while waiting or moving (REACTI).
INPUT_SAMPLE_S = 0.01
#: [percent] SPEED's range, monitor and program: VAL keeps a speed as a 16-bit count of
#: hundredths (a VAL command summary gives 0.01 to 327.67).
SPEED_RANGE = (0.01, 327.67)
#: [percent] The effective speed (monitor x program / 100) is capped here: 100 % is the
#: arm's rated joint speeds (the URDF's velocity limits), which no SPEED exceeds.
SPEED_CAP = 100.0


def speed_percent(value: float) -> float:
    """A SPEED [percent] as VAL keeps it: to 0.01, within :data:`SPEED_RANGE`.

    Raises:
        ValError: ``*ILLEGAL VALUE*``, outside 0.01 to 327.67 (or not a number).
    """
    lo, hi = SPEED_RANGE
    v = round(float(value), 2)
    if not lo <= v <= hi:  # NaN too
        raise ValError(MESSAGES["value"], detail=f"SPEED is {lo:g} to {hi:g} percent, got {value}")
    return v


#: VAL I's integers (SETI): 16 bits.
INT_RANGE = (-32768, 32767)
#: VAL's READY precision point [deg].
READY = JntAng(0.0, -90.0, 90.0, 0.0, 0.0, 0.0)
#: The nest here: every joint at zero [deg] (the 761's INIT, TR 259 Figure 1).
NEST = JntAng(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def instruction_table() -> str:
    """The Markdown tables of the instructions, the monitor's and the editor's commands.

    No units (the syntax says them).

    ``docs/val.md`` carries exactly this text between its table markers.
    """
    lines = ["Sources: " + "; ".join(f"**{k}**: {v}" for k, v in SOURCES.items()) + ".", ""]
    tables = (
        ("Program instructions", INSTRUCTIONS),
        ("Monitor", MONITOR_COMMANDS),
        ("Editor (EDIT)", EDITOR_COMMANDS),
    )
    for title, table in tables:
        lines += [f"### {title}", "", "| name | syntax | group | meaning | source |"]
        lines.append("|---|---|---|---|---|")
        for ins in table.values():
            syntax = ins.syntax.replace("|", "\\|")
            lines.append(
                f"| {ins.name} | `{syntax}` | {ins.group} | {ins.meaning} | {ins.source} |"
            )
        lines.append("")
    return "\n".join(lines)


#: Typed at the monitor, a command or a DO instruction that moves the arm is taken only when
#: spelled in full: the sources allow abbreviation (a unique prefix) without saying whether
#: a motion may be abbreviated, and a unique prefix is one typo from another word ("READ
#: ASSEMBLY1" was READY, and the arm moved). docs/val.md writes this choice down.
MOVES_THE_ARM = frozenset(n for n, i in INSTRUCTIONS.items() if i.group == "motion") | {
    "READY",
    "CALIB",
}
