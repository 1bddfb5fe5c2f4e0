#!/bin/sh
# Installs the Debian packages tubenet needs to build, test and plot (libinih: recipe files; python3-numpy:
# the Python package python/tubenet; Open MPI:
# distributed runs, tubenet builds without it too).
# Does nothing when everything is already present (make demo / make test / .ci/run call it).
set -e
PKGS="build-essential cmake pkg-config libgsl-dev librandom123-dev libinih-dev gnuplot-nox libopenmpi-dev openmpi-bin python3 python3-numpy"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "tubenet: installing missing Debian packages:$missing" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO apt-get update -q >/dev/null
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q $missing >/dev/null
