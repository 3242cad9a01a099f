#!/usr/bin/python3.11
"""Snakemake cluster-status script for Slurm: prints running / success / failed for a job id."""
import subprocess
import sys

job = sys.argv[1]
try:
    out = subprocess.run(["sacct", "-j", job, "--format=State", "--noheader", "--parsable2"],
                         capture_output=True, text=True, check=True).stdout.split()
except (OSError, subprocess.CalledProcessError):
    print("running")
    sys.exit(0)
state = out[0] if out else "PENDING"
if state.startswith("COMPLETED"):
    print("success")
elif any(state.startswith(s) for s in ("FAILED", "CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL", "DEADLINE")):
    print("failed")
else:
    print("running")
