"""The suite's own process helpers (tests/conftest.py): a test signals only processes of its
own tree, and a server whose parent has exited stays in that tree."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from .conftest import own_tree, signal_own

#: a child that starts a grandchild (sleeping) and exits at once, leaving it an orphan
ORPHAN = (
    "import subprocess, sys;"
    "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'],"
    " stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL);"
    "print(p.pid, flush=True)"
)


def test_an_orphan_stays_in_the_tree_and_is_the_only_one_signalled() -> None:
    out = subprocess.run([sys.executable, "-c", ORPHAN], capture_output=True, text=True,
                         check=True, timeout=60).stdout  # fmt: skip
    orphan = int(out.split()[0])
    try:
        # its parent has exited: it is this process's now (the subreaper), not init's
        deadline = time.monotonic() + 10
        while orphan not in own_tree() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert orphan in own_tree()
        assert os.getpid() not in own_tree() and os.getppid() not in own_tree()
        # a pid outside the tree is left alone: this process's parent, and pid 1
        assert signal_own({os.getppid(), 1}, signal.SIGCONT) == set()
        assert signal_own({orphan, os.getppid()}) == {orphan}
        deadline = time.monotonic() + 10
        while orphan in own_tree() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert orphan not in own_tree()  # killed: a zombie at most, and never live again
    finally:
        signal_own({orphan})
        try:
            os.waitpid(orphan, 0)  # reaped here, its subreaper
        except ChildProcessError:
            pass


def test_a_child_that_has_ended_is_not_signalled() -> None:
    """An ended child: a zombie (not yet reaped) is not live, and a reaped one's pid names
    nothing of this tree; neither is signalled nor raises."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    os.waitid(os.P_PID, child.pid, os.WEXITED | os.WNOWAIT)  # ended, left a zombie
    assert signal_own({child.pid}) == set()
    child.wait()  # reaped: the pid is free
    assert signal_own({child.pid}) == set()
