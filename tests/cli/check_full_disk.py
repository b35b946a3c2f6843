"""simulate into a disk that fills up: a one-line error, exit status 1 (no crash in HDF5 at exit),
no temporary left, every checkpoint left behind whole (inspect reads it), and with space again
--resume finishes the run from what was left.

Needs root to mount a small tmpfs; exits 77 (skipped) otherwise or when the mount fails.
Usage: check_full_disk.py GRANSTIFF SCENE SCRATCH
"""
import os
import subprocess
import sys
import tempfile

exe, scene, scratch = sys.argv[1:4]
if os.geteuid() != 0:
    print("not root: cannot mount a small tmpfs, skipped")
    sys.exit(77)
os.makedirs(scratch, exist_ok=True)
mnt = tempfile.mkdtemp(prefix="full-disk-", dir=scratch)
if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", mnt]).returncode != 0:
    print("mount failed, skipped")
    sys.exit(77)
env = dict(os.environ, OMP_NUM_THREADS="1")
try:
    run = os.path.join(mnt, "run")
    p = subprocess.run([exe, "simulate", scene, "--out", run], capture_output=True, text=True, env=env, timeout=300)
    print(p.stderr)
    assert p.returncode == 1, f"exit status {p.returncode}, expected 1 (a crash is negative)"
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granstiff: error: "), lines
    assert "No space left on device" in lines[0], lines[0]
    names = os.listdir(run)
    assert not [n for n in names if "granstiff-tmp" in n or n == ".granstiff-lock"], names
    for n in names:
        if n.endswith(".h5") and n != "history.h5":  # inspect reads checkpoints
            q = subprocess.run([exe, "inspect", os.path.join(run, n)], capture_output=True, text=True)
            assert q.returncode == 0, (n, q.stderr)
    # With room again, the run resumes from what the full disk left and finishes.
    subprocess.run(["mount", "-o", "remount,size=64m", mnt], check=True)
    p = subprocess.run([exe, "simulate", scene, "--resume", run], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert os.path.exists(os.path.join(run, "isotropic.h5"))
finally:
    subprocess.run(["umount", mnt])
    os.rmdir(mnt)
print("full disk: ok")
