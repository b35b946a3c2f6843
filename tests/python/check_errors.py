"""Bad input raises a Python exception with libstiff's message: a bad checkpoint as the CLI
reports it (CheckpointError), bad arrays and options as ValueError naming the argument and value.

usage: check_errors.py GRANSTIFF NOT_A_CHECKPOINT
"""
import subprocess
import sys

import numpy as np

import granstiff

exe, not_a_checkpoint = sys.argv[1], sys.argv[2]


def raises(kind, f, *args, **kw):
    try:
        f(*args, **kw)
    except kind as e:
        return str(e)
    raise AssertionError(f"{f.__name__}{args} did not raise {kind.__name__}")


for path in [not_a_checkpoint, "/nonexistent/x.h5"]:
    msg = raises(granstiff.CheckpointError, granstiff.read_network, path)
    assert isinstance(granstiff.CheckpointError(""), RuntimeError)
    cli = subprocess.run([exe, "solve", path], capture_output=True, text=True)
    assert cli.returncode != 0 and path in msg, (cli.returncode, msg)
    assert cli.stderr.strip() == f"granstiff: error: {msg}", (cli.stderr, msg)

R, d = 1e-4, 1.9e-4
pos = np.array([[0, 0, 0], [d, 0, 0]], dtype=float)
H = np.eye(3) * 1e-3
ok = dict(positions=pos, radii=np.full(2, R), cell=H, pairs=np.array([[0, 1]]), shifts=np.zeros((1, 3), int))
net = granstiff.network_from_arrays(**ok)
assert net.n_contacts == 1 and net.overlap[0] > 0


def bad(expected, **changes):
    msg = raises(ValueError, granstiff.network_from_arrays, **dict(ok, **changes))
    assert msg.startswith(expected), (msg, expected)


bad("positions: shape (2, 2), expected (N, 3)", positions=pos[:, :2])
bad("radii: shape (3,), expected (N,)", radii=np.full(3, R))
bad("radii[1] = -0.0001: must be > 0", radii=np.array([R, -R]))
bad("cell: shape (2, 2)", cell=np.eye(2))
bad("pairs[0] = (0, 5): index out of range for 2 particles", pairs=np.array([[0, 5]]))
bad("shifts: shape (1, 2)", shifts=np.zeros((1, 2), int))
bad("positions: element 3 (flat) is nan", positions=np.array([[0, 0, 0], [np.nan, 0, 0]]))
bad("pairs[0] = (0, 1), shift (0 0 1): contact network: contact 0 between particles 0 and 1 has overlap",
    shifts=np.array([[0, 0, 1]]))
bad("tangential_force: given with mu = 0", tangential_force=np.zeros((1, 3)))
msg = raises(ValueError, granstiff.network_from_arrays, **ok, mu=0.4, tangential_force=np.array([[1e-3, 0, 0]]))
assert "has a tangential force with normal component 0.001 N" in msg, msg
assert "bogus" in raises(ValueError, granstiff.solve, net, contacts="bogus")
assert "bogus" in raises(ValueError, granstiff.solve, net, solver="bogus")
assert raises(ValueError, granstiff.read_network, not_a_checkpoint, mu=-1).startswith("mu: -1")
print("bad input refused with its message")
