"""A stage stops cleanly: SIGTERM / SIGINT unwind it (partial outputs removed, exit status
128 + signal), pool workers die with their parent even when it is killed outright, stale
temporaries of a SIGKILLed write are removed the next time, and an interrupted MLflow run ends
as KILLED."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from fogl.io import atomic_dir

ROOT = Path(__file__).resolve().parents[1]

STAGE = textwrap.dedent(
    """
    import os, sys, time
    from pathlib import Path
    from fogl.cli import run
    from fogl.experiments.pool import WorkerPool
    from fogl.io import atomic_dir

    def nap(_):
        time.sleep(60)

    def main():
        with atomic_dir(Path(sys.argv[1]) / "out") as tmp:
            (tmp / "part.txt").write_text("half")
            with WorkerPool(2) as pool:  # the cells stage's pool
                pids = [os.getpid(), *pool.pids]
                (Path(sys.argv[1]) / "workers").write_text(" ".join(map(str, pids)))
                list(pool.imap_unordered(nap, range(int(sys.argv[2]))))

    if __name__ == "__main__":
        run(main)
    """
)


# dvc's way of starting a stage: through a shell, which dash (the usual /bin/sh) does not exec
# into the command, so the stage's parent is the waiting shell
LAUNCHER = textwrap.dedent(
    """
    import subprocess, sys
    subprocess.run(["/bin/sh", "-c", " ".join(sys.argv[1:])])
    """
)


def _start(
    tmp_path: Path, tasks: int = 2, via_shell: bool = False
) -> tuple[subprocess.Popen, list[int]]:
    """The stage (or, ``via_shell``, a launcher running it through ``/bin/sh -c``), and the pids
    of the stage and its two workers."""
    script = tmp_path / "stage.py"
    script.write_text(STAGE)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "old.txt").write_text("previous output")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    command = [sys.executable, str(script), str(tmp_path), str(tasks)]
    if via_shell:
        command = [sys.executable, "-c", LAUNCHER, *command]
    proc = subprocess.Popen(
        command,
        # a shell without job control starts background jobs with SIGINT ignored, and the
        # ignoring is inherited: give the stage the default, as a terminal's Ctrl-C finds it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    workers = tmp_path / "workers"
    deadline = time.monotonic() + 60
    while not workers.exists() or not workers.read_text():
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "the stage's pool did not start"
        time.sleep(0.1)
    return proc, [int(p) for p in workers.read_text().split()]


def _gone(pids: list[int], timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        alive = [p for p in pids if Path(f"/proc/{p}").exists() and _state(p) != "Z"]
        if not alive:
            return True
        time.sleep(0.1)
    return False


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "Z"


pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc")


@pytest.mark.parametrize("tasks", [2, 1], ids=["workers busy", "one worker idle"])
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_signal_stops_the_stage_and_removes_partial_outputs(tmp_path, sig, tasks):
    # with one task for two workers, one worker waits for a task (in multiprocessing.Pool it
    # holds the task queue's lock then, and Pool.terminate hangs)
    proc, workers = _start(tmp_path, tasks)
    time.sleep(1.0)  # let the workers take their tasks
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 128 + sig, err
    assert "stopped by signal" in err and "Traceback" not in err
    assert _gone(workers), "pool workers outlived the stage"
    assert (tmp_path / "out" / "old.txt").read_text() == "previous output"
    assert not list(tmp_path.glob(".out.*")), "partial output left behind"


def test_workers_die_with_a_killed_parent(tmp_path):
    proc, (_, *workers) = _start(tmp_path)
    proc.kill()  # SIGKILL: no handler runs in the stage itself
    proc.communicate(timeout=30)
    assert _gone(workers), "pool workers outlived their SIGKILLed parent"
    # the SIGKILLed write left its temporary; the next write of the same output removes it
    assert list(tmp_path.glob(".out.tmp-*"))
    with atomic_dir(tmp_path / "out") as tmp:
        (tmp / "new.txt").write_text("x")
    assert not list(tmp_path.glob(".out.tmp-*"))
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["new.txt"]


def test_stage_behind_a_shell_stops_when_its_launcher_is_killed(tmp_path):
    # as when `kill <dvc pid>` meets a stage that dvc started through /bin/sh -c: the shell
    # lives on, so the stage must notice its launcher's death itself
    launcher, pids = _start(tmp_path, via_shell=True)
    launcher.kill()
    launcher.communicate(timeout=30)
    assert _gone(pids, timeout=15), "the stage or its workers outlived the killed launcher"
    assert (tmp_path / "out" / "old.txt").read_text() == "previous output"
    assert not list(tmp_path.glob(".out.*")), "the stage did not unwind: partial output left"


def test_interrupted_mlflow_run_ends_killed(tmp_path, monkeypatch):
    import mlflow
    from mlflow.tracking import MlflowClient

    from fogl import tracking
    from fogl.errors import Terminated

    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")
    exp = tracking.init_store(root=tmp_path)
    ids = []
    with pytest.raises(Terminated):
        with tracking._mlflow_run(experiment_id=exp, run_name="parent") as parent:
            ids.append(parent.info.run_id)
            with tracking._mlflow_run(experiment_id=exp, run_name="child", nested=True) as child:
                ids.append(child.info.run_id)
                raise Terminated(signal.SIGTERM)
    with pytest.raises(ValueError):
        with tracking._mlflow_run(experiment_id=exp, run_name="broken") as broken:
            ids.append(broken.info.run_id)
            raise ValueError("an error, not an interruption")
    client = MlflowClient()
    assert [client.get_run(i).info.status for i in ids] == ["KILLED", "KILLED", "FAILED"]
    assert mlflow.active_run() is None
