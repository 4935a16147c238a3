"""``vqmdp run``: Snakemake's locks are removed only when no live Snakemake process works in
the directory; otherwise it refuses and names the process."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from vqmdp import rerun

SNAKEFILE = 'rule a:\n    output: "a.txt"\n    shell: "echo made > a.txt"\n'


@pytest.fixture
def killed_workflow(tmp_path):
    """A one-rule workflow whose Snakemake was killed: its output lock is still there."""
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    locks = tmp_path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.output.lock").write_text("a.txt\n")  # as Snakemake writes it
    return tmp_path


@pytest.fixture
def job_script(killed_workflow):
    """A live process that looks like a Snakemake job: a script under .snakemake/scripts/,
    running in the workflow's directory."""
    script = killed_workflow / ".snakemake" / "scripts" / "tmpjob.sleep.py"
    script.parent.mkdir(parents=True)
    script.write_text("import time\ntime.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, str(script)], cwd=killed_workflow)
    deadline = time.monotonic() + 10
    while not rerun.live_snakemake(killed_workflow) and time.monotonic() < deadline:
        time.sleep(0.05)
    yield proc
    proc.kill()
    proc.wait()


@pytest.mark.parametrize("cmdline,expected", [
    (["/venv/bin/python", "/venv/bin/snakemake", "--cores", "2"], True),
    (["snakemake", "-n"], True),
    (["/usr/bin/python3", "-m", "snakemake", "--target-jobs", "a:"], True),
    (["python", "/w/.snakemake/scripts/tmpab12.puddle_cluster.py"], True),
    (["python", "-m", "pytest", "tests/test_snakemake.py"], False),
    (["tail", "-f", "/w/.snakemake/log/x.snakemake.log"], False),
    (["vim", "Snakefile"], False),
])
def test_what_counts_as_snakemake(cmdline, expected):
    assert rerun.is_snakemake(cmdline) is expected


def test_workflow_directory_follows_snakemakes_directory_option(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert rerun.workflow_directory(["--cores", "2"]) == tmp_path.resolve()
    assert rerun.workflow_directory(["-d", "sub", "t.csv"]) == (tmp_path / "sub").resolve()
    assert rerun.workflow_directory(["--directory=/tmp/x"]) == Path("/tmp/x").resolve()


def test_refuses_while_a_job_of_that_directory_is_alive(killed_workflow, job_script):
    with pytest.raises(rerun.Busy, match=f"pid {job_script.pid}: .*tmpjob.sleep.py"):
        rerun.prepare(["--cores", "1", "-d", str(killed_workflow)])
    assert rerun.lock_files(killed_workflow), "a live run's lock must stay"
    # the command line says so and exits 3, without starting Snakemake
    done = subprocess.run([sys.executable, "-m", "vqmdp.cli", "run", "--cores", "1"],
                          cwd=killed_workflow, capture_output=True, text=True, timeout=60)
    assert done.returncode == 3, done.stderr
    assert "Snakemake is still running" in done.stderr and str(job_script.pid) in done.stderr
    assert not (killed_workflow / "a.txt").exists()


def test_a_process_elsewhere_does_not_hold_the_directory(killed_workflow, job_script,
                                                         tmp_path_factory):
    other = tmp_path_factory.mktemp("other")
    assert rerun.live_snakemake(other) == []
    assert [pid for pid, _ in rerun.live_snakemake(killed_workflow)] == [job_script.pid]


def test_stale_lock_is_removed_and_the_run_finishes(killed_workflow):
    # plain Snakemake refuses: the lock of the killed run is still there
    plain = subprocess.run([*rerun.snakemake_command(), "--cores", "1"], cwd=killed_workflow,
                           capture_output=True, text=True, timeout=120)
    assert plain.returncode != 0 and "cannot be locked" in plain.stdout + plain.stderr
    done = subprocess.run([sys.executable, "-m", "vqmdp.cli", "run", "--cores", "1"],
                          cwd=killed_workflow, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert (killed_workflow / "a.txt").read_text() == "made\n"
    assert rerun.lock_files(killed_workflow) == []


CONFIG_SNAKEFILE = ('configfile: "c1.yaml"\n'
                    'rule a:\n    output: "a.txt"\n    shell: "echo {config[word]} > a.txt"\n')


@pytest.mark.parametrize("typed, made", [
    (["a.txt", "--cores", "1"], "one"),                                         # target first
    (["--cores", "1", "--configfile", "c1.yaml", "c2.yaml", "--", "a.txt"], "two"),
    (["-n", "--cores", "1", "--configfile", "c1.yaml", "c2.yaml", "--", "a.txt"], None),
])
def test_every_order_a_user_types_runs_after_a_kill(killed_workflow, typed, made):
    """The flags vqmdp adds (--unlock for the stale lock, --rerun-incomplete) are options
    wherever the user put the target and whether or not a ``--`` ends the options."""
    (killed_workflow / "Snakefile").write_text(CONFIG_SNAKEFILE)
    (killed_workflow / "c1.yaml").write_text("word: one\n")
    (killed_workflow / "c2.yaml").write_text("word: two\n")
    done = subprocess.run([sys.executable, "-m", "vqmdp.cli", "run", *typed],
                          cwd=killed_workflow, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert rerun.lock_files(killed_workflow) == []
    if made is None:    # a dry run makes nothing
        assert not (killed_workflow / "a.txt").exists()
        assert "a.txt" in done.stdout + done.stderr
    else:
        assert (killed_workflow / "a.txt").read_text() == made + "\n"


def test_added_flags_come_before_a_double_dash(tmp_path):
    cmd = rerun.prepare(["--configfile", "a.yaml", "b.yaml", "--", "t.csv", "-d", "x"],
                        snakemake=["false"])
    assert cmd == ["false", "--rerun-incomplete", "--configfile", "a.yaml", "b.yaml", "--",
                   "t.csv", "-d", "x"]
    # after "--" a word is a target: neither a directory option nor the user's --ri
    assert rerun.workflow_directory(["--", "-d", "x"]) == Path.cwd().resolve()
    assert rerun.prepare(["--", "--ri"], snakemake=["false"])[1] == "--rerun-incomplete"


def test_without_locks_nothing_is_unlocked(tmp_path):
    # no lock: the command is Snakemake with --rerun-incomplete added once, nothing run before
    cmd = rerun.prepare(["--cores", "2", "-d", str(tmp_path)], snakemake=["false"])
    assert cmd == ["false", "--rerun-incomplete", "--cores", "2", "-d", str(tmp_path)]
    cmd = rerun.prepare(["--ri", "-d", str(tmp_path)], snakemake=["false"])
    assert cmd.count("--rerun-incomplete") + cmd.count("--ri") == 1


def test_only_run_passes_unknown_arguments_on(capsys):
    from vqmdp import cli

    with pytest.raises(SystemExit) as exit_:
        cli.main(["validate", "config.yaml", "--cores", "2"])
    assert exit_.value.code == 2 and "unrecognized arguments: --cores 2" in capsys.readouterr().err


def test_two_runs_take_turns(tmp_path):
    """While one ``vqmdp run`` checks and unlocks, a second one waits for its turn."""
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom vqmdp import rerun\n"
         "with rerun.one_at_a_time(sys.argv[1]):\n    print('held', flush=True)\n"
         "    time.sleep(1.0)\n", str(tmp_path)], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline() == "held\n"
    t0 = time.monotonic()
    with rerun.one_at_a_time(tmp_path):
        waited = time.monotonic() - t0
    holder.wait()
    assert waited > 0.5, "both held the lock at once"
