"""driver/rank0.py: rank 0's result, or its error, on every rank."""

import subprocess
import sys
from pathlib import Path

import pytest
from mpi4py import MPI

from driver.rank0 import on_rank0

ROOT = Path(__file__).resolve().parent.parent


def test_value_of_rank0():
    assert on_rank0(MPI.COMM_WORLD, lambda: {"a": 1}) == {"a": 1}


def test_error_of_rank0_is_raised():
    def fail():
        raise ValueError("no such line")
    with pytest.raises(ValueError, match="no such line"):
        on_rank0(MPI.COMM_WORLD, fail)


def test_error_on_rank0_reaches_every_rank_instead_of_a_hang():
    # before, rank 1 went on to the next collective and waited for ever; the timeout is the
    # failure mode this guards against
    # each rank records whether it raised; rank 0 alone prints, so the ranks' output cannot
    # interleave on the shared stdout
    script = (
        "from mpi4py import MPI\n"
        "from driver.rank0 import on_rank0\n"
        "comm = MPI.COMM_WORLD\n"
        "def fail():\n"
        "    raise RuntimeError('rank 0 failed')\n"
        "raised = False\n"
        "try:\n"
        "    on_rank0(comm, fail)\n"
        "except RuntimeError:\n"
        "    raised = True\n"
        "everyone = comm.gather(raised, root=0)\n"
        "if comm.rank == 0:\n"
        "    print(everyone, flush=True)\n"
    )
    mpiexec = Path(sys.executable).parent / "mpiexec"
    out = subprocess.run([str(mpiexec), "-n", "2", sys.executable, "-c", script], cwd=ROOT,
                         capture_output=True, text=True, timeout=60, check=True).stdout
    assert out.strip() == "[True, True]"
