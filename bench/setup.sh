#!/bin/sh
# setup.sh -- install what the peer benchmark (bench/peers.sh) needs on top
# of mrb's own build: Debian's Octave (ode15s), Python 3 with NumPy and SciPy
# (solve_ivp BDF and the exact reference by expm_multiply) and GNU time
# (/usr/bin/time, for the peak memory).  Only what is missing is installed,
# so it is safe to run again.  Run as root or with sudo available:
#
#   sh bench/setup.sh
set -eu

packages="octave python3-numpy python3-scipy time"

if ! command -v apt-get >/dev/null 2>&1 || ! command -v dpkg-query >/dev/null 2>&1; then
    echo "bench/setup.sh: this machine has no apt-get (not Debian or Ubuntu);" \
         "install with your system's tool: $packages" >&2
    exit 2
fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=$(for p in $packages; do installed "$p" || printf ' %s' "$p"; done)
if [ -z "$missing" ]; then
    echo "bench/setup.sh: already installed: $packages"
else
    [ "$(id -u)" -eq 0 ] && SUDO="" || SUDO=sudo
    echo "bench/setup.sh: apt-get update, then installing$missing"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# say what the benchmark will run
octave-cli --version | head -1
/usr/bin/python3 -c 'import numpy, scipy; print("NumPy %s, SciPy %s" % (numpy.__version__, scipy.__version__))'
[ -x /usr/bin/time ] && echo "GNU time: /usr/bin/time"
echo "bench/setup.sh: ready; 'sh bench/peers.sh' runs the benchmark"
