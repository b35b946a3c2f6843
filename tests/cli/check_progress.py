#!/usr/bin/python3
"""A solve on a terminal shows its phases on a progress line (stderr); piped, it draws nothing.
Usage: check_progress.py GRANSTIFF CHECKPOINT"""
import os
import pty
import subprocess
import sys

granstiff, checkpoint = sys.argv[1], sys.argv[2]
args = [granstiff, "solve", checkpoint, "--contacts", "sliding", "--consistent", "--json"]

master, slave = pty.openpty()
p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=slave)
os.close(slave)
drawn = b""
while True:
    try:
        chunk = os.read(master, 4096)
    except OSError:  # the child closed the terminal
        break
    if not chunk:
        break
    drawn += chunk
out, _ = p.communicate()
text = drawn.decode(errors="replace")
for phase in ("removing rattlers", "assembling K", "solving the six strain columns", "checking the slip states"):
    if phase not in text:
        sys.exit(f"the terminal's progress line never said {phase!r}: {text!r}")
if "ETA" not in text or "\r[" not in text:
    sys.exit(f"no progress bar with an ETA was drawn: {text!r}")
if p.returncode != 0 or not out.lstrip().startswith(b"{"):
    sys.exit(f"solve failed or its JSON was not alone on stdout (status {p.returncode})")

piped = subprocess.run(args, capture_output=True)
if piped.returncode != 0 or b"ETA" in piped.stderr or b"\r" in piped.stderr:
    sys.exit(f"with stderr not a terminal the progress line was drawn anyway: {piped.stderr[:300]!r}")
print("progress on a terminal, none in a pipe")
