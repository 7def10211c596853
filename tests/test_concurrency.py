"""Two commands on one directory at once, and kills: a second writer is refused naming the first, a reader is
refused while a writer writes, a lock left by a killed command blocks nothing, and the pool workers of a killed
evaluation neither go on writing beside the next one nor outlive it for good (curricdsl/locks.py)."""

from __future__ import annotations

import fcntl
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT

pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)

TUTORIAL = str(ROOT / "curricula" / "tutorial.curric")

# a command that holds the lock of a directory alone, as `evaluate` or `train` does while it writes there: an
# flock on DIR/.curricc.lock, with who holds it written in (curricdsl/locks.py, docs/runs.md)
HOLDER = """
import fcntl, json, os, socket, sys, time
os.makedirs(sys.argv[1], exist_ok=True)
fd = os.open(os.path.join(sys.argv[1], ".curricc.lock"), os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
os.write(fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "command": "curricc evaluate",
                         "since": "2026-01-01 00:00:00"}).encode())
print("held", flush=True)
time.sleep(3600)  # killed by the test
"""


def _hold(directory: Path) -> subprocess.Popen:
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(directory)], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline() == "held\n"
    return holder


def _kill(process: subprocess.Popen) -> None:
    process.kill()
    process.wait()


def test_a_second_evaluation_into_the_same_out_is_refused_naming_the_first(tmp_path, cli):
    out = tmp_path / "out"
    holder = _hold(out)
    try:
        done = cli("evaluate", TUTORIAL, "--preset", "smoke", "--out", str(out))
    finally:
        _kill(holder)
    assert done.returncode == 2, done.stderr
    assert f"{out}: in use: `curricc evaluate` (pid {holder.pid} on " in done.stderr
    assert "hint: wait for it to end" in done.stderr and "Traceback" not in done.stderr
    assert sorted(p.name for p in out.iterdir()) == [".curricc.lock"]  # nothing of the evaluation written


def test_a_second_train_of_the_same_run_is_refused(tmp_path, cli):
    run = tmp_path / "runs" / "tutorial" / "driving-drive" / "seed-0"
    holder = _hold(run)
    try:
        done = cli("train", TUTORIAL, "--skill", "driving", "--generations", "2", "--population", "8",
                   "--episodes", "2", "--runs", "1", "--resume", "--out", str(tmp_path / "runs"))
    finally:
        _kill(holder)
    assert done.returncode == 2, done.stderr
    assert f"in use: `curricc evaluate` (pid {holder.pid} on " in done.stderr
    assert not (run / "history.jsonl").exists()  # not one generation appended beside the holder's


@pytest.mark.parametrize("command", [("report", "--no-animation"), ("verify", "--retrain", "0")])
def test_a_reader_is_refused_while_an_evaluation_writes(tmp_path, cli, command):
    out = tmp_path / "out"
    holder = _hold(out)
    try:
        done = cli(command[0], str(out), *command[1:])
    finally:
        _kill(holder)
    assert done.returncode == 2, done.stderr
    assert f"in use: `curricc evaluate` (pid {holder.pid} on " in done.stderr
    assert f"then run `curricc {command[0]} {out}" in done.stderr
    assert not (out / "report").exists()


def test_a_lock_left_by_a_killed_command_blocks_nothing(tmp_path):
    from curricdsl.evaluate.evaluation import evaluate

    out = tmp_path / "out"
    _kill(_hold(out))  # kill -9: its lock file stays, holding nothing
    assert (out / ".curricc.lock").exists()
    summary = evaluate(Path(TUTORIAL), out, preset="smoke", log=lambda *a, **k: None)
    assert [o["status"] for o in summary["outcomes"]] == ["finished"]


def test_the_same_evaluation_again_keeps_its_summary_until_it_writes_the_new_one(tmp_path, monkeypatch):
    """Killed while it runs, a finished evaluation asked for again with the same plan is still finished; with
    another plan its old summary.json goes first (it is not that plan's)."""
    from curricdsl.evaluate import evaluation

    out, quiet = tmp_path / "out", (lambda *a, **k: None)
    evaluation.evaluate(Path(TUTORIAL), out, preset="smoke", log=quiet)

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # as a kill before the first run ends

    monkeypatch.setattr(evaluation, "run_all", killed)
    with pytest.raises(KeyboardInterrupt):
        evaluation.evaluate(Path(TUTORIAL), out, preset="smoke", log=quiet)
    assert (out / "summary.json").exists()  # every row's `needs` compared as a list, as evaluation.json has it
    with pytest.raises(KeyboardInterrupt):
        evaluation.evaluate(Path(TUTORIAL), out, preset="smoke", runs=2, log=quiet)
    assert not (out / "summary.json").exists()


# an evaluation's pool, as executor.run_all starts it, whose one worker sleeps in a job; argv[2]: "watch" to
# give the worker the evaluation's pid (it ends once it is gone), else not
POOL = """
import os, sys, time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from curricdsl import locks
from curricdsl.evaluate.threads import start_worker
with locks.writing(Path(sys.argv[1]), "curricc evaluate", hint=""):
    parent = os.getpid() if sys.argv[2] == "watch" else None
    given = (1, parent, locks.inherited()) if hasattr(locks, "inherited") else (1,)  # (1,): before the mend
    pool = ProcessPoolExecutor(1, mp_context=get_context("spawn"), initializer=start_worker, initargs=given)
    worker = pool.submit(os.getpid).result()
    pool.submit(time.sleep, 120)
    time.sleep(1)  # the worker in that job, not waiting for one (which ends it once the pool is gone)
    print(worker, flush=True)
    time.sleep(3600)  # killed by the test
"""


def _pool(directory: Path, watch: bool) -> tuple[subprocess.Popen, int]:
    evaluation = subprocess.Popen([sys.executable, "-c", POOL, str(directory), "watch" if watch else "no"],
                                  stdout=subprocess.PIPE, text=True)
    return evaluation, int(evaluation.stdout.readline())


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in status  # a zombie, waiting for init to reap it, has ended


def _locked(path: Path) -> bool:
    fd = os.open(path, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")
def test_the_workers_of_a_killed_evaluation_end(tmp_path):
    evaluation, worker = _pool(tmp_path / "out", watch=True)
    _kill(evaluation)
    deadline = time.monotonic() + 10
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.05)
    if _alive(worker):
        os.kill(worker, signal.SIGKILL)
        pytest.fail("the worker outlived the evaluation that started it")
    _released(tmp_path / "out" / ".curricc.lock")  # its other threads may end a moment after its main one


def _released(lock: Path) -> None:
    deadline = time.monotonic() + 10
    while _locked(lock) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _locked(lock)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")
def test_a_worker_still_running_keeps_the_evaluation_locked(tmp_path):
    evaluation, worker = _pool(tmp_path / "out", watch=False)
    _kill(evaluation)
    try:
        assert _alive(worker)
        assert _locked(tmp_path / "out" / ".curricc.lock")  # no next evaluation beside it
    finally:
        os.kill(worker, signal.SIGKILL)
    _released(tmp_path / "out" / ".curricc.lock")
