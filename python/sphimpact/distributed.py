"""One run over several MPI ranks (the core's ``distributed/``): how a process learns that mpirun
started it, hands the communicator to the core, and keeps output and messages to rank 0.

Start: ``sphimpact run CASE --ranks N`` (which starts mpirun: ``launch.py``), ``mpirun -n N python -m
sphimpact run CASE ...`` (or ``python -m mpi4py`` around a script
that calls ``Simulation.distribute()``). Each rank sets up the same bodies; at its first step the
core cuts the global storage order into N contiguous ranges on block boundaries, weighted by each
particle's bond count, and each rank then computes its own particles, receiving its ghosts (the
bond partners owned by other ranks) from their owners. Results are bit for bit a serial run's.

mpi4py is imported only when the process was started by mpirun with more than one rank, so a
serial run never loads MPI. mpi4py (PyPI) must be built against the MPI the core links (Open MPI
from Debian here); ``make test`` installs both.

A checkpoint holds the whole run's state (rank 0 writes it from the state gathered there): resumed
on any number of ranks, every rank reads it and the core cuts the order again for them.

Fracture and contact between bodies are distributed too: each pair's state has one owning rank,
which ships its changes to the other end's rank; contact candidates come from every rank's
positions. The updated-Lagrangian scheme re-sorts its particles at each list rebuild: every rank then
gathers the whole state and the ranges are cut again. Not distributed yet (refused in one line): a
failure criterion with the updated-Lagrangian scheme, rigid walls,
a failure criterion's nonlocal_radius wider than the kernel support, the body force,
prescribed-velocity particles.
"""
from __future__ import annotations

import os
import sys
import time

from . import _core
from . import checkpoint as _checkpoint

# What mpirun (Open MPI, MPICH/Hydra, PMIx launchers) puts in each rank's environment: its world size.
_SIZE_VARIABLES = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS")

_active = None  # the communicator runs are distributed over (activate), or None


def launched_ranks() -> int:
    """The number of ranks mpirun started this process among (1 when not started by mpirun)."""
    for name in _SIZE_VARIABLES:
        value = os.environ.get(name)
        if value and value.isdigit():
            return int(value)
    return 1


def launched() -> bool:
    """Whether mpirun (or another MPI launcher) started this process, on any number of ranks."""
    return any(os.environ.get(name) for name in _SIZE_VARIABLES)


def launched_rank() -> int:
    """This process's rank among those mpirun started (0 when not started by mpirun)."""
    for name in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"):
        value = os.environ.get(name)
        if value and value.isdigit():
            return int(value)
    return 0


def world():
    """mpi4py's COMM_WORLD when this process is one of several mpirun ranks, else None."""
    if launched_ranks() <= 1:
        return None
    if not _core.has_mpi:
        raise RuntimeError("started on several ranks, but this build of sphimpact has no MPI: install Open MPI "
                           "(libopenmpi-dev) and rebuild (make install)")
    try:
        from mpi4py import MPI
    except ImportError as e:
        raise RuntimeError("started on several ranks, but mpi4py is not installed: pip install mpi4py") from e
    return MPI.COMM_WORLD


def activate(comm=None):
    """Distribute the runs this process makes from here on (runner.sph_scheme) over ``comm``
    (default: world()); returns it (None when there is one rank)."""
    global _active
    _active = comm if comm is not None else world()
    return _active


def deactivate() -> None:
    global _active
    _active = None


def active():
    """The communicator runs are distributed over, or None."""
    return _active


def rank() -> int:
    return _active.Get_rank() if _active is not None else 0


def is_root() -> bool:
    return rank() == 0


def fail(message: str, code: int) -> None:
    """An error on this rank: one line naming it on stderr, then every rank stopped (MPI_Abort).
    A rank other than 0 waits a moment first: when the error is one that every rank meets (a set-up
    refusal), rank 0's abort ends the others before they print theirs, so one line is printed."""
    r = rank()
    if r != 0:
        time.sleep(1.0)
    print(f"sphimpact: rank {r}: {message}", file=sys.stderr, flush=True)
    _active.Abort(code)


class RankMethods:
    """The ``Simulation`` methods of a run over several ranks (mixed into ``solver.Simulation``, whose
    ``_core`` they use)."""

    def distribute(self, comm) -> None:
        """Spread this run over the ranks of the mpi4py communicator ``comm`` (``sphimpact.distributed``):
        on every rank, with the same bodies, before the first step (and before ``restore_checkpoint``,
        which then continues the run on these ranks, whatever rank count wrote it). Each rank then
        computes its own range of particles; results are bit for bit a serial run's. What is not
        distributed yet is refused in one line ("ranks > 1: contact with rigid walls is not distributed yet")."""
        self._core.distribute(comm.py2f())

    @property
    def distributed(self) -> bool:
        return self._core.distributed

    @property
    def rank(self) -> int:
        """This process's rank (0 in a serial run)."""
        return self._core.rank

    def halo(self) -> dict:
        """This rank's share: ``owned`` particles, ``ghosts`` (the bond partners it receives from
        other ranks at each exchange), ``contact_halo`` (the other ranks' particles near its own
        whose positions it received at the last contact-list build; 0 without contact) and
        ``exchanged_doubles`` (received over the run so far; 8 bytes each). A serial run owns every
        particle and has no ghosts."""
        c = self._core
        return {"owned": c.owned_count, "ghosts": c.ghost_count, "contact_halo": c.contact_halo_count,
                "exchanged_doubles": c.exchanged_doubles}

    def gather(self, everyone: bool = True) -> None:
        """On ranks: make this rank's copy of the state complete (every rank's with ``everyone``, else
        rank 0's only), so that ``get`` and the energies read what a serial run holds. Collective:
        every rank calls it; nothing in a serial run."""
        self._core.gather(bool(everyone))

    def _write_on_root(self, path: str, run: dict | None) -> None:
        """The checkpoint file, from rank 0 only, of the state gathered there (collective): a serial run's."""
        self._core.gather_for_checkpoint()
        if self._core.rank == 0:
            _checkpoint.write(path, self._core.save_state(), self.dim, run)
