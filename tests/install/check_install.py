"""`cmake --install` into a fresh prefix, then a project outside the tree built against the
installed package: its static solve of a checkpoint must give the installed CLI's A, and the
installed Python module must import from the prefix.

usage: check_install.py CMAKE BUILD_DIR CONSUMER_SOURCE SCRATCH CHECKPOINT CXX LIBDIR PYTHON_MODULE(0|1) [LINKER_FLAGS]
"""
import glob
import json
import os
import shutil
import subprocess
import sys

cmake, build, consumer_src, scratch, checkpoint, cxx, libdir, python_module = sys.argv[1:9]
linker_flags = sys.argv[9] if len(sys.argv) > 9 else ""
prefix = os.path.join(scratch, "prefix")
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)


def run(*args, **kw):
    r = subprocess.run(list(args), capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
    return r.stdout


run(cmake, "--install", build, "--prefix", prefix)
for f in ["bin/granstiff", "bin/granstiff_plot_run.py", "bin/granstiff_pipeline_report.py",
          f"{libdir}/libgranstiff_dem.a", f"{libdir}/libgranstiff_stiff.a",
          f"{libdir}/cmake/granstiff/granstiffConfig.cmake", f"{libdir}/cmake/granstiff/granstiffConfigVersion.cmake",
          f"{libdir}/cmake/granstiff/granstiffTargets.cmake",
          "include/granstiff/libdem/io/checkpoint.hpp", "include/granstiff/libstiff/solve/static_solve.hpp",
          "share/doc/granstiff/LICENSE", "share/doc/granstiff/CITATION.cff"]:
    assert os.path.isfile(os.path.join(prefix, f)), f"not installed: {f}"
# Only the public header sets: the engine's internals stay in the tree.
for f in ["libdem/force/pair_sweep.hpp", "libdem/io/h5_util.hpp", "libstiff/solve/steps.hpp"]:
    assert not os.path.exists(os.path.join(prefix, "include/granstiff", f)), f"internal header installed: {f}"

consumer_build = os.path.join(scratch, "consumer-build")
# The sanitizer flags go to the consumer's compiler too: Eigen allocates differently under ASan
# (its own aligned malloc), and a matrix allocated by the library must be freed the same way.
run(cmake, "-S", consumer_src, "-B", consumer_build, "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}",
    f"-DCMAKE_CXX_COMPILER={cxx}", f"-DCMAKE_CXX_FLAGS={linker_flags}", f"-DCMAKE_EXE_LINKER_FLAGS={linker_flags}")
run(cmake, "--build", consumer_build)
ours = json.loads(run(os.path.join(consumer_build, "consumer"), checkpoint))
cli = json.loads(run(os.path.join(prefix, "bin/granstiff"), "solve", checkpoint, "--contacts", "frozen", "--json"))
a, b = ours["A_mandel"], cli["A_mandel"]
norm = sum(x * x for row in b for x in row) ** 0.5
diff = sum((x - y) ** 2 for ra, rb in zip(a, b) for x, y in zip(ra, rb)) ** 0.5
assert norm > 0 and diff <= 1e-12 * norm, f"consumer A differs from the CLI's: |dA|/|A| = {diff / norm:.3e}"
assert ours["n_contacts"] == cli["n_contacts"] > 0, (ours["n_contacts"], cli["n_contacts"])
print(f"consumer: A as the installed CLI's (|dA|/|A| = {diff / norm:.1e}), {ours['n_contacts']} contacts")

if python_module == "1":
    site = os.path.join(prefix, "lib/python3/dist-packages")
    assert glob.glob(os.path.join(site, "granstiff*.so")), f"no Python module in {site}"
    out = run("/usr/bin/python3", "-c", "import granstiff, sys; print(granstiff.__file__); print(granstiff.__version__)",
              env=dict(os.environ, PYTHONPATH=site))
    path, version = out.split()
    assert os.path.realpath(path).startswith(os.path.realpath(prefix)), path
    cli_version = run(os.path.join(prefix, "bin/granstiff"), "--version")
    assert version + "+" in cli_version, (version, cli_version)
    print(f"python: granstiff {version} from {path}")
