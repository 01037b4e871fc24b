"""Starting one run on several ranks of this machine from sphimpact itself: ``sphimpact run CASE
--ranks N`` and the sweeps' ``--ranks-per-run k`` start ``mpirun -n N python -m sphimpact run ...``
(the same interpreter) and return mpirun's exit status.

What mpirun is given, each only where it is needed: ``-q`` (the one line of a failing rank is the
message, not Open MPI's banner around it); ``--bind-to none`` (each rank runs OpenMP threads, which
Open MPI's default binding at two ranks or fewer would put on one core); ``--oversubscribe`` when N
exceeds the cores; ``--allow-run-as-root`` when running as root. In the environment, unless the
user set them: ``OMPI_MCA_mpi_yield_when_idle=1`` (a waiting rank gives its core to the ones
computing), shared memory between the ranks and the launcher on loopback (every rank is on this
machine, which then needs no network), and, in a container, shared memory without the single-copy
mechanism containers often refuse (open-mpi/ompi#4948). Runs across machines: start mpirun with the
cluster's own settings, ``mpirun -n N python -m sphimpact run CASE ...``.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys

from .cases import ParameterError

# What a run on this machine's ranks needs of Open MPI, set unless the environment has them already.
LOCAL_MCA = {"OMPI_MCA_mpi_yield_when_idle": "1", "OMPI_MCA_btl": "self,vader",
             "OMPI_MCA_oob_tcp_if_include": "lo"}
CONTAINER_MCA = {"OMPI_MCA_btl_vader_single_copy_mechanism": "none"}


def parse_ranks(value, option: str = "--ranks") -> int:
    """A rank count from the command line's text (or an int): an integer >= 1, else ParameterError
    (one line naming the option and the range)."""
    text = str(value).strip()
    if isinstance(value, bool) or not text.lstrip("+").isdigit() or int(text) < 1:
        raise ParameterError(f"{option}: must be an integer >= 1, got {value!r}")
    return int(text)


def physical_cores() -> int:
    """The cores Open MPI counts as slots: those this process may run on, the hardware threads of
    a core counted once."""
    allowed = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else set(range(os.cpu_count() or 1))
    cores = set()
    for cpu in allowed:
        topology = f"/sys/devices/system/cpu/cpu{cpu}/topology"
        try:
            with open(f"{topology}/core_id") as f, open(f"{topology}/physical_package_id") as g:
                cores.add((g.read().strip(), f.read().strip()))
        except OSError:
            cores.add(("cpu", str(cpu)))
    return len(cores) or 1


def in_container() -> bool:
    return os.path.exists("/.dockerenv") or os.path.exists("/run/.containerenv")


def mpirun_path(option: str = "--ranks") -> str:
    """mpirun on PATH; ParameterError (one line naming the option) when there is none."""
    found = shutil.which("mpirun")
    if found is None:
        raise ParameterError(f"{option}: mpirun not found on PATH (Debian: apt-get install openmpi-bin "
                             "libopenmpi-dev)")
    return found


def command(ranks: int, sphimpact_args: list[str], mpirun: str | None = None) -> list[str]:
    """mpirun's command line for ``python -m sphimpact SPHIMPACT_ARGS`` on ``ranks`` ranks here."""
    cmd = [mpirun or mpirun_path(), "-q", "-n", str(ranks), "--bind-to", "none"]
    if ranks > physical_cores():
        cmd.append("--oversubscribe")
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd + [sys.executable, "-m", "sphimpact", *sphimpact_args]


def environment(base: dict | None = None) -> dict:
    """The ranks' environment: ``base`` (default os.environ) with what LOCAL_MCA (and in a
    container CONTAINER_MCA) names added where base does not set it."""
    env = dict(os.environ if base is None else base)
    for key, value in {**LOCAL_MCA, **(CONTAINER_MCA if in_container() else {})}.items():
        env.setdefault(key, value)
    return env


def run(ranks: int, sphimpact_args: list[str]) -> int:
    """``python -m sphimpact SPHIMPACT_ARGS`` on ``ranks`` ranks of this machine, its output on
    ours; mpirun's exit status. Ctrl-C reaches mpirun too (the same process group), which stops
    the ranks: this process waits for that rather than leaving them behind."""
    proc = subprocess.Popen(command(ranks, sphimpact_args), env=environment())
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.send_signal(signal.SIGINT)  # (when the signal came to this process alone)
        return proc.wait()


def run_captured(ranks: int, sphimpact_args: list[str]) -> subprocess.CompletedProcess:
    """The same, its standard output dropped and its standard error kept (text), for a sweep's run."""
    return subprocess.run(command(ranks, sphimpact_args), env=environment(), stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
