"""What a run says while it runs: its messages and a progress line every `seconds`.

    progress = Progress(comm, stream, seconds=5.0)
    progress.say("RUN: resumed at chunk 40, tau = 12.5")
    progress.start(tau); ...; now = progress.due()   # collective
    if now is not None: line = progress.line(settings, values, step, now)

Rank 0 writes to the stream; the other ranks say nothing.
"""

from __future__ import annotations

import time

from driver.settings import RunSettings


class Progress:
    """The messages of one run (rank 0, to `stream`) and the timing of its progress lines."""

    def __init__(self, comm, stream, seconds: float):
        self.comm = comm
        self.is_root = comm.Get_rank() == 0
        self.stream = stream
        self.seconds = float(seconds)

    def say(self, text: str) -> None:
        if self.is_root:
            print(text, file=self.stream, flush=True)

    def start(self, tau: float) -> None:
        """The session starts at τ = tau: the ETA is from this session's rate."""
        self._wall = time.perf_counter()
        self._session = (time.perf_counter(), tau)

    def seconds_left(self) -> float:
        """Until the next line is due (the fix ends the LAMMPS run then)."""
        return max(0.0, self.seconds - (time.perf_counter() - self._wall))

    def due(self) -> float | None:
        """The time of a line due now, None if none is (collective)."""
        now = time.perf_counter()
        # rank 0's clock decides, so that every rank issues the same LAMMPS commands
        if not self.comm.bcast(now - self._wall >= self.seconds, root=0):
            return None
        self._wall = now
        return now

    def line(self, settings: RunSettings, values: dict, step: int, now: float) -> str:
        """The progress line at `now` from the fix's values (driver.rescaling.FIX_VECTOR)."""
        s, v = settings, values
        tau = v["tau"]
        wall0, tau0 = self._session
        rate = (tau - tau0) / max(now - wall0, 1e-9)
        eta = ""
        if s.tau_end is not None and rate > 0:
            eta = f", ETA {(s.tau_end - tau) / rate:.0f} s"
        return (f"tau {tau:.2f}, t {v['t']:.4g}, E_real {v['E']:.3e}, "
                f"lambda {v['lambda']:.4g}, kappa {v['kappa']:.4f} (set {s.kappa}), "
                f"step {step}{eta}")
