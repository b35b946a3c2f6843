#!/usr/bin/python3
"""granstiff's exit statuses (docs/cli.md): 0 done, 1 failed, 2 a wrong command line; the nearest
subcommand is suggested; the Python that draws figures is found as documented.
Usage: check_exit_status.py GRANSTIFF RUN_DIR (a triaxial run with star points)"""
import os
import re
import subprocess
import sys
import tempfile

granstiff, run_dir = sys.argv[1], sys.argv[2]
failures = []


def check(args, status, pattern, env=None):
    p = subprocess.run([granstiff] + args, capture_output=True, text=True, env=env)
    if p.returncode != status or not re.search(pattern, p.stderr + p.stdout):
        failures.append(f"granstiff {' '.join(args)}: status {p.returncode} (want {status}), "
                        f"output {p.stderr.strip()[:300]!r} does not match {pattern!r}")
    return p


check(["simulat"], 2, r"^granstiff: error: no subcommand 'simulat' \(did you mean 'simulate'\?\)")
check(["sovle", "x.h5"], 2, r"did you mean 'solve'")
check(["pipe"], 2, r"did you mean 'pipeline'")
check(["frobnicate"], 2, r"no subcommand 'frobnicate'; the subcommands are: simulate inspect solve plot probe pipeline import ")
check([], 2, r"granstiff: error: A subcommand is required")
check(["solve"], 2, r"^granstiff solve: error: checkpoint is required \(granstiff solve --help\)")
check(["solve", "x.h5", "--contacts", "bogus"], 2, r"granstiff solve: error: --contacts: bogus")
check(["inspect", "a.h5", "b.h5"], 2, r"granstiff inspect: error: .*not expected: b.h5")
check(["inspect", "/nonexistent/x.h5"], 1, r"^granstiff: error: checkpoint /nonexistent/x.h5")
check(["--help"], 0, r"Exit status: 0 done, 1 failed")
check(["solve", "--help"], 0, r"--contacts")
check(["--version"], 0, r"^\d+\.\d+\.\d+")

# Python: GRANSTIFF_PYTHON is the user's choice (no other is tried), and it is named when it fails.
env = dict(os.environ, GRANSTIFF_PYTHON="/bin/false")
check(["plot", run_dir, "--out", tempfile.mkdtemp()], 1,
      r"plot: no Python with h5py, matplotlib and numpy: tried /bin/false \(GRANSTIFF_PYTHON\): cannot import", env)
env = dict(os.environ, GRANSTIFF_PYTHON="/nonexistent/python3")
check(["pipeline", "--report-only", "--out", tempfile.mkdtemp()], 1,
      r"pipeline: no Python .*tried /nonexistent/python3 \(GRANSTIFF_PYTHON\): not an executable", env)
# A python3 on PATH without the modules is passed over for /usr/bin/python3.
fake = tempfile.mkdtemp()
with open(os.path.join(fake, "python3"), "w") as f:
    f.write("#!/bin/sh\nexit 1\n")
os.chmod(os.path.join(fake, "python3"), 0o755)
env = {k: v for k, v in os.environ.items() if k != "GRANSTIFF_PYTHON"}
env["PATH"] = fake + ":" + env.get("PATH", "")
out = tempfile.mkdtemp()
check(["plot", run_dir, "--out", out], 0, r"", env)
if not os.path.getsize(os.path.join(out, "path_q.png")):
    failures.append("plot with a broken python3 first on PATH drew no path_q.png")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("exit statuses, suggestions and the Python search as documented")
