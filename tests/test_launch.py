"""`sphimpact run CASE --ranks N` and the sweeps' `--ranks-per-run k` (sphimpact.launch): what mpirun
is given and when, and the one-line refusals, none of which needs mpirun to run (the runs on ranks
themselves: test_distributed.py)."""
from __future__ import annotations

import os
import sys

import pytest

from sphimpact import cli, launch
from sphimpact.cases import ParameterError


@pytest.mark.parametrize("text,ranks", [("1", 1), ("3", 3), (" 2 ", 2), (4, 4)])
def test_rank_counts_parse(text, ranks):
    assert launch.parse_ranks(text) == ranks


@pytest.mark.parametrize("text", ["0", "-1", "two", "1.5", "", True])
def test_a_bad_rank_count_names_the_option_and_the_range(text):
    with pytest.raises(ParameterError, match=r"^--ranks-per-run: must be an integer >= 1, got "):
        launch.parse_ranks(text, "--ranks-per-run")


def test_mpirun_is_given_oversubscribe_and_root_only_when_needed(monkeypatch):
    monkeypatch.setattr(launch, "physical_cores", lambda: 2)
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    cmd = launch.command(2, ["run", "parkes"], mpirun="/usr/bin/mpirun")
    assert cmd == ["/usr/bin/mpirun", "-q", "-n", "2", "--bind-to", "none", sys.executable, "-m", "sphimpact",
                   "run", "parkes"]
    monkeypatch.setattr(os, "geteuid", lambda: 0)
    cmd = launch.command(3, ["run", "parkes"], mpirun="/usr/bin/mpirun")
    assert cmd[:8] == ["/usr/bin/mpirun", "-q", "-n", "3", "--bind-to", "none", "--oversubscribe",
                       "--allow-run-as-root"]


def test_the_environment_keeps_what_the_user_set(monkeypatch):
    monkeypatch.setattr(launch, "in_container", lambda: False)
    env = launch.environment({"OMPI_MCA_mpi_yield_when_idle": "0", "PATH": "/bin"})
    assert env["OMPI_MCA_mpi_yield_when_idle"] == "0" and env["PATH"] == "/bin"
    assert env["OMPI_MCA_btl"] == "self,vader" and env["OMPI_MCA_oob_tcp_if_include"] == "lo"
    assert "OMPI_MCA_btl_vader_single_copy_mechanism" not in env
    assert launch.environment({})["OMPI_MCA_mpi_yield_when_idle"] == "1"
    monkeypatch.setattr(launch, "in_container", lambda: True)
    assert launch.environment({})["OMPI_MCA_btl_vader_single_copy_mechanism"] == "none"


def test_the_ranks_get_the_run_arguments_without_ranks():
    parser, _ = cli._parser()
    args = parser.parse_args(["run", "parkes", "--set", "dx=0.002", "--ranks", "2", "--out", "o", "--set", "V0=5",
                              "--checkpoint-every", "5min", "--quiet"])
    assert cli._run_arguments(args) == ["run", "parkes", "--out", "o", "--checkpoint-every", "5min", "--set",
                                        "dx=0.002", "--set", "V0=5", "--quiet"]
    args = parser.parse_args(["run", "--resume", "d", "--ranks=3"])
    assert cli._run_arguments(args) == ["run", "--resume", "d"]


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.fixture
def no_mpirun_started(monkeypatch):
    """Fails the test if mpirun would be started; no launcher's variables in the environment."""
    for name in ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK", "PMI_SIZE", "PMI_RANK", "PMIX_SIZE", "PMIX_RANK",
                 "MPI_LOCALNRANKS"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(launch, "run", lambda *a, **k: pytest.fail("mpirun started"))


@pytest.mark.parametrize("n", ["0", "-1", "two", "1.5"])
def test_bad_ranks_on_the_command_line_give_one_line_and_status_2(n, capsys, no_mpirun_started):
    assert cli.main(["run", "parkes", "--ranks", n]) == 2
    assert _one_line(capsys) == f"sphimpact: error: --ranks: must be an integer >= 1, got {n!r}"


def test_no_mpirun_gives_one_line_and_status_2(monkeypatch, capsys, no_mpirun_started):
    monkeypatch.setenv("PATH", "/nonexistent")
    assert cli.main(["run", "parkes", "--ranks", "2"]) == 2
    assert _one_line(capsys).startswith("sphimpact: error: --ranks: mpirun not found on PATH")


@pytest.mark.parametrize("rank", ["0", "1"])
def test_ranks_inside_a_started_mpirun_gives_one_line_from_rank_0_and_status_2(rank, monkeypatch, capsys,
                                                                                  no_mpirun_started):
    monkeypatch.setenv("OMPI_COMM_WORLD_SIZE", "2")
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", rank)
    assert cli.main(["run", "parkes", "--ranks", "2"]) == 2
    if rank == "0":
        assert _one_line(capsys).startswith("sphimpact: error: --ranks: not inside a run mpirun started already")
    else:
        assert capsys.readouterr().err == ""


def test_ranks_1_runs_serially_in_this_process(tmp_path, capsys, no_mpirun_started):
    out = tmp_path / "one"
    assert cli.main(["run", "parkes", "--set", "dx=0.002", "--set", "t_end=5e-5", "--set", "series=10", "--quiet",
                     "--out", str(out), "--ranks", "1"]) == 0
    assert (out / "summary.json").exists() and (out / "results.h5").exists()


@pytest.mark.parametrize("command", [["sweep", "spall", "--vary", "v_impact=100,150"],
                                     ["limit", "spall", "--param", "v_impact", "--lo", "100", "--hi", "150",
                                      "--outcome", "spalled"]])
def test_a_bad_ranks_per_run_is_one_line_before_any_pool_starts(command, capsys, tmp_path, monkeypatch):
    from sphimpact import sweep
    monkeypatch.setattr(sweep, "open_pool", lambda *a, **k: pytest.fail("a pool started"))
    assert cli.main(command + ["--out", str(tmp_path), "--ranks-per-run", "0"]) == 2
    assert _one_line(capsys) == "sphimpact: error: --ranks-per-run: must be an integer >= 1, got '0'"
    monkeypatch.setenv("PATH", "/nonexistent")
    assert cli.main(command + ["--out", str(tmp_path), "--ranks-per-run", "2"]) == 2
    assert _one_line(capsys).startswith("sphimpact: error: --ranks-per-run: mpirun not found on PATH")


@pytest.mark.parametrize("args,message", [
    (["run", "parkes", "--set", "bogus=1"], "sphimpact: error: bogus: unknown parameter of case 'parkes'"),
    (["run", "parkes", "--set", "dx=-1"], "sphimpact: error: dx: must be > 0"),
    (["run"], "sphimpact: error: the following arguments are required: case"),
    (["run", "--resume", "/nonexistent/run"], "sphimpact: error: checkpoint: no file /nonexistent/run/checkpoint.h5")])
def test_bad_run_arguments_with_ranks_are_one_line_before_any_rank_starts(args, message, monkeypatch, capsys,
                                                                           no_mpirun_started):
    monkeypatch.setattr(launch, "mpirun_path", lambda option="--ranks": "/usr/bin/mpirun")
    assert cli.main(args + ["--ranks", "2"]) == 2
    assert _one_line(capsys).startswith(message)
