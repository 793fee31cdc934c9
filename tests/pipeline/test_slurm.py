"""The SLURM profile against a real, local one-node SLURM (slurmctld, slurmd, slurmdbd).

`tests/slurm/start-local-slurm.sh` installs (if needed) and starts the cluster;
`tests/slurm/stop-local-slurm.sh` stops what it started. See tests/slurm/README.md.

* A plain local `pytest` skips these tests when SLURM cannot be started here (not
  root, no apt, ...) or Snakemake's SLURM executor plugin is not installed (the
  ``slurm`` extra). With CI=true they FAIL instead: CI must exercise them.
* Set JAMSHEAR_SLURM_TESTS=0 to skip them on purpose (ignored when CI=true).
* A missing piece of the pipeline (workflow/Snakefile, config/smoke.yaml, the CLI) is a
  failure, never a skip.
* Every Snakemake run is wrapped in `timeout -k` (Snakemake keeps waiting for running
  jobs after SIGTERM) and its leftover SLURM jobs are cancelled afterwards.
* On failure the Snakemake log, the SLURM job logs, `sacct` and the daemon logs are
  printed.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SLURM_DIR = REPO / "tests" / "slurm"
PROFILE = REPO / "profiles" / "slurm"
RUN_DIR = Path(os.environ.get("JAMSHEAR_SLURM_DIR", "/tmp/jamshear-slurm"))
ACCOUNT = os.environ.get("JAMSHEAR_SLURM_ACCOUNT", "jamshear")
PARTITION = "debug"
START_TIMEOUT_S = int(os.environ.get("JAMSHEAR_SLURM_START_TIMEOUT", "1200"))
RUN_TIMEOUT_S = int(os.environ.get("JAMSHEAR_SLURM_RUN_TIMEOUT", "1800"))

# Options that make the profile fit the test node: 2 CPUs, fast status checks,
# small runtime/mem defaults, the test cluster's account and partition. A
# --default-resources on the command line replaces the profile's list as a whole.
TEST_OVERRIDES = [
    "--cores",
    "2",
    "--max-threads",
    "2",
    "--slurm-init-seconds-before-status-checks",
    "3",
    "--seconds-between-status-checks",
    "3",
    "--slurm-keep-successful-logs",
    "--default-resources",
    f"slurm_account={ACCOUNT}",
    f"slurm_partition={PARTITION}",
    "runtime=10",
    "mem_mb=1000",
]


def _in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() == "true"


def _unavailable(msg: str):
    if _in_ci():
        pytest.fail(f"CI=true and the local SLURM is unavailable: {msg}", pytrace=False)
    pytest.skip(msg)


def _tail(path: Path, n: int = 60) -> str:
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as err:
        return f"<cannot read {path}: {err}>"
    return "\n".join(lines[-n:])


def _sh(cmd: str, timeout: int = 30) -> str:
    try:
        out = subprocess.run(
            cmd, shell=True, capture_output=True, text=True, timeout=timeout, check=False
        )
    except subprocess.SubprocessError as err:
        return f"<{cmd}: {err}>"
    return out.stdout + out.stderr


def rule_logs(workdir: Path, run_output: str, limit: int = 8) -> str:
    """Tails of the logs of the failed jobs named in a Snakemake output."""
    names = list(dict.fromkeys(re.findall(r"log: (\S+) \(check log file", run_output)))
    parts = []
    for name in names[:limit]:
        parts += [f"===== rule log {name} =====", _tail(workdir / name, 40)]
    return "\n".join(parts)


def slurm_diagnostics(workdir: Path | None = None) -> str:
    """Everything worth reading when a run through SLURM went wrong."""
    parts = [
        "===== sacct (all jobs) =====",
        _sh(
            "sacct -a -o JobID,JobName%40,Account,Partition,AllocCPUS,ReqMem,"
            "Timelimit,Elapsed,State,ExitCode"
        ),
        "===== squeue =====",
        _sh("squeue -a"),
        "===== sinfo =====",
        _sh("sinfo -N -l"),
    ]
    if workdir is not None:
        for log in sorted((workdir / ".snakemake" / "slurm_logs").rglob("*.log")):
            parts += [f"===== SLURM job log {log.relative_to(workdir)} =====", _tail(log, 80)]
        for log in sorted((workdir / ".snakemake" / "log").glob("*.log"))[-2:]:
            parts += [f"===== Snakemake log {log.relative_to(workdir)} =====", _tail(log, 150)]
    for name in ("slurmctld.log", "slurmd.log", "slurmdbd.log", "munged.log", "mariadb.log"):
        parts += [f"===== {RUN_DIR / 'log' / name} =====", _tail(RUN_DIR / "log" / name, 60)]
    return "\n".join(parts)


def _start_cluster() -> subprocess.CompletedProcess:
    """Run tests/slurm/start-local-slurm.sh (TimeoutExpired past START_TIMEOUT_S)."""
    return subprocess.run(
        ["bash", str(SLURM_DIR / "start-local-slurm.sh")],
        capture_output=True,
        text=True,
        timeout=START_TIMEOUT_S,
        check=False,
    )


@pytest.fixture(scope="session")
def local_slurm():
    """Start the local SLURM for the session; stop the daemons it started afterwards."""
    if not _in_ci() and os.environ.get("JAMSHEAR_SLURM_TESTS", "1") == "0":
        pytest.skip("JAMSHEAR_SLURM_TESTS=0")
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        _unavailable('the SLURM executor plugin is not installed (pip install -e ".[dev,slurm]")')
    if not shutil.which("timeout"):
        _unavailable("coreutils `timeout` not found")
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        _unavailable("the local SLURM needs root (package install, slurmd)")
    if not shutil.which("apt-get") and not shutil.which("slurmctld"):
        _unavailable("neither SLURM nor apt-get is available")
    try:
        proc = _start_cluster()
    except subprocess.TimeoutExpired as err:
        subprocess.run(["bash", str(SLURM_DIR / "stop-local-slurm.sh")], check=False)
        _unavailable(f"start-local-slurm.sh timed out after {START_TIMEOUT_S}s: {err}")
    print(proc.stdout)
    if proc.returncode != 0:
        subprocess.run(["bash", str(SLURM_DIR / "stop-local-slurm.sh")], check=False)
        _unavailable(
            f"start-local-slurm.sh failed (rc={proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
        )
    started_here = "already running" not in proc.stdout
    yield {"account": ACCOUNT, "partition": PARTITION, "run_dir": RUN_DIR}
    if started_here:
        stop = subprocess.run(
            ["bash", str(SLURM_DIR / "stop-local-slurm.sh")],
            capture_output=True,
            text=True,
            timeout=180,
            check=False,
        )
        print(stop.stdout, stop.stderr)


def run_snakemake(args: list[str], workdir: Path, log_name: str, timeout_s: int = RUN_TIMEOUT_S):
    """Run snakemake in `workdir` under `timeout -k`, cancel its leftover SLURM jobs.

    Returns (returncode, combined output); the output also goes to workdir/log_name.
    """
    cmd = ["timeout", "-k", "30", str(timeout_s), "snakemake", *args]
    env = dict(os.environ)
    env.pop("SLURM_JOB_ID", None)
    proc = subprocess.run(
        cmd,
        cwd=workdir,
        capture_output=True,
        text=True,
        env=env,
        check=False,
        timeout=timeout_s + 120,
    )
    output = f"$ {' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}"
    (workdir / log_name).write_text(output)
    run_id = re.search(r"SLURM run ID: (\S+)", output)
    if run_id and shutil.which("scancel"):
        # a timed-out or failed run leaves its jobs queued: the job name is the run id
        subprocess.run(["scancel", f"--name={run_id.group(1)}"], check=False, capture_output=True)
    return proc.returncode, output


def _slurm_job_states(run_output: str) -> dict[str, str]:
    """sacct states of the jobs a Snakemake run submitted, by SLURM job id."""
    ids = re.findall(r"submitted with SLURM jobid (\d+)", run_output)
    if not ids:
        return {}
    out = subprocess.run(
        ["sacct", "-n", "-X", "-P", "-j", ",".join(ids), "-o", "JobID,State,Account,Partition"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return {line.split("|")[0]: line for line in out.splitlines() if line}


# --------------------------------------------------------------------------- static

#: settings of profiles/slurm that the workflow profile must not change. (`resources`
#: and `cores` may differ: in cluster mode mem_mb/_cores are per-job ("local") scoped,
#: so they only bound the width of a group job.)
PROTECTED = {
    "executor",
    "jobs",
    "retries",
    "default-resources",
    "set-resources",
    "groups",
    "group-components",
    "latency-wait",
    "max-jobs-per-second",
    "seconds-between-status-checks",
    "max-status-checks-per-second",
}
#: rules that must stay on the submit host (the Snakefile's localrules), by exact name
#: (phi_c_bisect, an engine job, does go to SLURM), and the figure rules fig01 ... fig18
LOCAL_RULES = (
    "aggregate",
    "aggregate_scan",
    "aggregate_scan_fine",
    "phi_c",
    "analyze",
    "report",
    "resolved_config",
    "reproduce-paper",
)
LOCAL_RULE_PREFIX = "fig"


def _load_profile(path: Path) -> dict:
    import yaml

    for name in ("profile.yaml", "config.yaml"):
        if (path / name).is_file():
            return yaml.safe_load((path / name).read_text()) or {}
    return {}


def test_slurm_profile_is_complete():
    prof = _load_profile(PROFILE)
    assert prof["executor"] == "slurm"
    assert int(prof["retries"]) >= 1
    assert prof["rerun-incomplete"] is True
    assert int(prof["slurm-init-seconds-before-status-checks"]) >= 20
    assert set(prof["group-components"]) <= set(prof["groups"].values())
    # Snakemake 9 re-applies group-components on every DAG pass (compounding it):
    # keep it small, see docs/slurm.md "Grouping"
    assert all(int(n) <= 3 for n in prof["group-components"].values())
    assert "slurm_account" not in prof.get("default-resources", {}), "account is the user's"
    assert "slurm_partition" not in prof.get("default-resources", {}), "partition is the user's"


def test_default_profile_does_not_override_slurm_profile():
    """profiles/default is loaded as the *workflow profile* on every run from the repo
    root, `--profile profiles/slurm` included, and wins key by key: it must not touch
    the cluster settings."""
    default = _load_profile(REPO / "profiles" / "default")
    slurm = _load_profile(PROFILE)
    clashes = {
        k: (default[k], slurm.get(k))
        for k in default
        if default[k] != slurm.get(k) and (k in PROTECTED or k.startswith("slurm-"))
    }
    assert not clashes, (
        f"profiles/default overrides these profiles/slurm settings (default, slurm): {clashes}"
    )
    assert "executor" not in default or default["executor"] in ("local", "slurm")


# --------------------------------------------------------------------------- trivial

TRIVIAL_SNAKEFILE = textwrap.dedent(
    """
    localrules: all, gather

    rule all:
        input: "gathered.txt", "flaky.txt"

    # stands in for the many short compute jobs; grouped by the profile (shear: run)
    rule shear:
        output: "out/{i}.txt"
        resources:
            runtime=lambda wc, attempt: 2 * attempt,
            mem_mb=lambda wc, attempt: 100 * attempt,
        shell: "echo shear {wildcards.i} slurm_job=${{SLURM_JOB_ID:-none}} > {output}"

    # fails on its first attempt: the profile's `retries` must resubmit it
    rule flaky:
        output: "flaky.txt"
        resources:
            runtime=lambda wc, attempt: 3 * attempt,
        shell:
            '''
            if [ ! -e flaky.marker ]; then touch flaky.marker; exit 3; fi
            echo flaky slurm_job=${{SLURM_JOB_ID:-none}} runtime={resources.runtime} > {output}
            '''

    # aggregation stays on the submit host (localrules)
    rule gather:
        input: expand("out/{i}.txt", i=range(4))
        output: "gathered.txt"
        shell: "cat {input} > {output}; echo gather slurm_job=${{SLURM_JOB_ID:-none}} >> {output}"
    """
)


@pytest.mark.slurm
@pytest.mark.slow
def test_profile_runs_trivial_workflow(local_slurm, tmp_path):
    """The profile submits through the real SLURM, polls sacct, groups, retries, keeps
    local rules local."""
    (tmp_path / "Snakefile").write_text(TRIVIAL_SNAKEFILE)
    rc, output = run_snakemake(
        ["--profile", str(PROFILE), *TEST_OVERRIDES],
        tmp_path,
        "snakemake-slurm.log",
        timeout_s=600,
    )
    if rc != 0:
        print(output[-20000:])
        print(rule_logs(tmp_path, output))
        print(slurm_diagnostics(tmp_path))
    assert rc == 0, f"snakemake through SLURM failed (rc={rc}); logs printed above"

    shear = [(tmp_path / "out" / f"{i}.txt").read_text().split() for i in range(4)]
    shear_jobs = {fields[2] for fields in shear}
    assert "slurm_job=none" not in shear_jobs, "shear ran outside SLURM"
    assert len(shear_jobs) < 4, f"the 4 shear jobs were not grouped: {shear_jobs}"
    gathered = (tmp_path / "gathered.txt").read_text()
    assert "gather slurm_job=none" in gathered, "a localrule was submitted to SLURM"

    flaky = (tmp_path / "flaky.txt").read_text().split()
    assert flaky[1] != "slurm_job=none"
    assert flaky[2] == "runtime=6", "the retry did not get attempt=2 resources"

    states = _slurm_job_states(output)
    # the group jobs + 2 attempts of flaky
    assert len(states) == len(shear_jobs) + 2, states
    summary = sorted(line.split("|")[1] for line in states.values())
    assert summary == ["COMPLETED"] * (len(shear_jobs) + 1) + ["FAILED"], states
    for line in states.values():
        _, _, account, partition = line.split("|")
        assert (account, partition) == (ACCOUNT, PARTITION), line


# --------------------------------------------------------------------------- pipeline

PIPELINE_PARTS = ("workflow", "config", "profiles")
IGNORE = shutil.ignore_patterns(".snakemake", "results", "__pycache__", "*.pyc")


def _copy_pipeline(dest: Path) -> Path:
    dest.mkdir(parents=True)
    for part in PIPELINE_PARTS:
        src = REPO / part
        if src.is_dir():
            shutil.copytree(src, dest / part, ignore=IGNORE)
        elif src.is_file():
            shutil.copy2(src, dest / part)
    return dest


@pytest.mark.slurm
@pytest.mark.slow
def test_smoke_pipeline_through_slurm_matches_local_run(local_slurm, tmp_path):
    """config/smoke.yaml through `--profile profiles/slurm` gives the local run's results
    (docs/smoke_fingerprint.json, bit for bit)."""
    # the pipeline is part of this repository: a missing piece is a failure, never a skip
    missing = [p for p in ("config/smoke.yaml", "workflow/Snakefile") if not (REPO / p).exists()]
    if shutil.which("jamshear") is None:
        missing.append("the jamshear CLI on PATH")
    assert not missing, f"the pipeline is incomplete: {', '.join(missing)} missing"

    target = ["reproduce-paper", "--configfile", "config/smoke.yaml"]
    slurm_dir = _copy_pipeline(tmp_path / "slurm")

    rc, output = run_snakemake(
        ["--profile", "profiles/slurm", *target, *TEST_OVERRIDES],
        slurm_dir,
        "snakemake-slurm.log",
    )
    if rc != 0:
        print(output[-30000:])
        print(rule_logs(slurm_dir, output))
        print(slurm_diagnostics(slurm_dir))
    assert rc == 0, f"smoke pipeline through SLURM failed (rc={rc}); logs printed above"
    states = _slurm_job_states(output)
    assert states, "nothing was submitted to SLURM"
    # failed attempts that `retries` made good are allowed (rc == 0), but shown
    failed = {k: v for k, v in states.items() if v.split("|")[1] != "COMPLETED"}
    if failed:
        print(f"SLURM jobs that failed and were retried: {failed}")
    # what went to SLURM: .snakemake/slurm_logs/rule_<rule> or group_<group>
    submitted = {p.name for p in (slurm_dir / ".snakemake" / "slurm_logs").iterdir()}
    stray = sorted(
        s
        for s in submitted
        if s.startswith("rule_") and (s[5:] in LOCAL_RULES or s[5:].startswith(LOCAL_RULE_PREFIX))
    )
    assert any(s.startswith("group_") for s in submitted), f"no group job: {submitted}"

    # the local run's results are the committed fingerprint (tests/pipeline/
    # test_pipeline_e2e.py checks a local smoke run against it): the same bits through
    # SLURM without a second smoke run here
    from jamshear.pipeline import fingerprint

    assert (slurm_dir / "results/dataset.nc").exists(), "the SLURM run produced no dataset"
    diffs = fingerprint.compare(
        fingerprint.fingerprint(slurm_dir / "results"),
        fingerprint.read(REPO / "docs" / "smoke_fingerprint.json"),
    )
    assert not diffs, "the SLURM run differs from the local one:\n" + "\n".join(diffs)
    # checked last, so that a failure here still tells whether the data agree
    assert not stray, f"these should be localrules but were submitted to SLURM: {stray}"


# --------------------------------------------------------------------------- restart


def _running(jobid: str, timeout_s: float = 60.0) -> bool:
    """Whether SLURM job ``jobid`` reaches RUNNING within ``timeout_s``."""
    import time

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        state = _sh(f"squeue -h -j {jobid} -o %T").strip()
        if state == "RUNNING":
            return True
        time.sleep(0.5)
    return False


@pytest.mark.slurm
@pytest.mark.slow
def test_start_recovers_from_a_killed_cluster(local_slurm):
    """A cluster killed with its host (every daemon SIGKILLed while a job runs, as at the
    end of a session) must not block the next start: its recovered "running" job held
    the node and the self-test job pended for ever (CI of 2026-12-22). The job here takes
    the whole node (--exclusive), as the CI's did. Runs last in this file: it replaces the
    session's cluster by a new one (the fixture stops that one)."""
    import signal

    jobid = _sh(
        f"sbatch --parsable -A {ACCOUNT} -p {PARTITION} -t 5 --mem 50 --exclusive -o /dev/null "
        "--wrap 'sleep 287'"
    ).strip()
    assert jobid.isdigit(), f"sbatch failed: {jobid}"
    assert _running(jobid), f"job {jobid} never ran:\n{slurm_diagnostics()}"
    pids_file = RUN_DIR / "pids"
    daemons = [line.split() for line in pids_file.read_text().splitlines() if line.strip()]
    assert {name for name, _ in daemons} >= {"slurmctld", "slurmd", "slurmdbd"}, daemons
    # the job's own processes die with the host too (they are not among the daemons)
    _sh(f"pkill -KILL -f 'slurmstepd: \\[{jobid}\\.'; pkill -KILL -f 'slee[p] 287'")
    for _, pid in daemons:
        try:
            os.kill(int(pid), signal.SIGKILL)
        except ProcessLookupError:
            pass
    proc = _start_cluster()
    if proc.returncode != 0:
        print(slurm_diagnostics())
    assert proc.returncode == 0, f"restart failed:\n{proc.stdout}\n{proc.stderr[-5000:]}"
    assert "stale or partial cluster found" in proc.stdout, proc.stdout
    assert "COMPLETED (sacct works)" in proc.stdout, proc.stdout
    # the killed job is not back (the state it left was cleared)
    assert _sh("squeue -h -o %i").strip() == "", _sh("squeue -a")
