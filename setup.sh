#!/bin/sh
# setup.sh -- on a fresh Debian machine: install what mrb needs to build and
# run (NumPy and SciPy for its Python module), build it, and run the
# reference model.  'sh setup.sh --tests' also installs what only the test
# suite uses (meshio, a second reader of the ParaView files; valgrind; clang
# for the sanitizers and the fuzzer) and builds, without running the model.  Run from the top of the source tree, as root
# (or with sudo available).  Safe to run again.
set -eu
cd "$(dirname "$0")"

tests=0
case "${1:-}" in
    --tests) tests=1 ;;
    "") ;;
    *) echo "usage: sh setup.sh [--tests]" >&2; exit 2 ;;
esac
packages="build-essential autoconf automake libtool pkg-config flex bison
  libsuitesparse-dev libsundials-dev liblapack-dev libblas-dev libopenblas-dev libmatio-dev
  libarpack2-dev libjansson-dev libnlopt-dev gnuplot-nox python3-numpy python3-scipy libopenmpi-dev openmpi-bin"
test_packages="python3-meshio valgrind clang"
[ "$tests" -eq 0 ] || packages="$packages $test_packages"

if ! command -v apt-get >/dev/null 2>&1 || ! command -v dpkg-query >/dev/null 2>&1; then
    # not Debian or Ubuntu: say what to install, in the names other systems
    # use, and build if it is all there
    cat >&2 <<'NOTE'
setup: this script installs packages with apt-get (Debian, Ubuntu), which
this machine does not have.  Install these with your system's tool:
  Fedora:   sudo dnf install gcc make autoconf automake libtool pkgconf flex bison
              suitesparse-devel sundials-devel lapack-devel blas-devel openblas-devel matio-devel
              arpack-devel jansson-devel NLopt-devel gnuplot python3-numpy python3-scipy openmpi-devel
  Arch:     sudo pacman -S base-devel flex bison suitesparse sundials lapack blas openblas
              libmatio arpack jansson nlopt gnuplot python-numpy python-scipy openmpi
  Homebrew: brew install autoconf automake libtool pkg-config flex bison suite-sparse
              sundials lapack openblas libmatio arpack jansson nlopt gnuplot numpy scipy open-mpi
(numpy and scipy are needed by the Python module.)  The tests also use
meshio for Python 3, valgrind and clang (Fedora: python3-meshio valgrind
clang; Arch: python-meshio valgrind clang; Homebrew: 'pip install meshio').
configure names anything still missing.
NOTE
    missing=""
else
    missing=""
    for p in $packages; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
    done
fi
if [ -n "$missing" ]; then
    echo "setup: installing$missing"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

[ -x configure ] || autoreconf -fi
[ -f Makefile ] || ./configure
make -j"$(nproc 2>/dev/null || echo 2)"
if [ "$tests" -eq 1 ]; then
    echo "setup: mrb and the test tools are ready; 'make check' runs the tests"
    exit 0
fi

echo
echo "setup: mrb is built; running the reference model"
./mrb run models/prism.mrb
echo
echo "setup: the six-panel figure is prism/transient_prism.png (and .svg), the response prism/transient.csv"
ls prism/transient_prism.png prism/transient.csv >/dev/null
