#!/usr/bin/env python3
"""The checkpoint's provenance names the commit the binary was built from: granstiff inspect
--json's git_hash (and --version's suffix) against `git rev-parse` of the source tree, with
"+dirty" when tracked files differ. Exit 77 (skipped) outside a git checkout."""
import json
import subprocess
import sys

granstiff, checkpoint, source = sys.argv[1:4]
try:
    head = subprocess.run(["git", "-C", source, "rev-parse", "--short=12", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
except (OSError, subprocess.CalledProcessError):
    print("not a git checkout: skipped")
    sys.exit(77)
dirty = subprocess.run(["git", "-C", source, "diff", "--quiet", "HEAD", "--"]).returncode != 0
expected = head + ("+dirty" if dirty else "")
written = json.loads(subprocess.run([granstiff, "inspect", "--json", checkpoint], check=True,
                                    capture_output=True, text=True).stdout)["git_hash"]
version = subprocess.run([granstiff, "--version"], check=True, capture_output=True, text=True).stdout.strip()
print(f"source {expected}, checkpoint {written}, --version {version}")
if written != expected or not version.endswith("+" + expected):
    sys.exit(f"provenance names {written} (--version {version}), the source tree is at {expected}")
