#!/usr/bin/env python3
"""Snakemake --cluster-status for SLURM (examples/study/profiles/slurm): prints
"running", "success" or "failed" for the job id sbatch --parsable printed.

Without a status command Snakemake waits for a job's own marker files, and waits
forever for a job SLURM killed (time or memory limit, node lost). Standard library
only; needs sacct (SLURM accounting). A job sacct does not know yet (accounting
lags behind a submission) is "running".
"""
import subprocess
import sys

RUNNING = {
    "PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "REQUEUED", "REQUEUE_HOLD",
    "REQUEUE_FED", "RESIZING", "SUSPENDED", "STAGE_OUT", "SIGNALING",
}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: slurm_status.py JOBID")
    job = sys.argv[1].split(";")[0]  # --parsable prints "id" or "id;cluster"
    try:
        out = subprocess.run(
            ["sacct", "-j", job, "-X", "-n", "-P", "-o", "State"],
            capture_output=True, text=True, check=True, timeout=60,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        print("running")  # sacct unreachable for now: ask again later
        return
    states = [line.split()[0] for line in out.splitlines() if line.strip()]
    if not states or states[-1] in RUNNING:
        print("running")
    elif states[-1] == "COMPLETED":
        print("success")
    else:
        print("failed")  # FAILED, TIMEOUT, OUT_OF_MEMORY, CANCELLED by ..., NODE_FAIL, ...


if __name__ == "__main__":
    main()
