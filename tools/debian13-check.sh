#!/bin/bash
# debian13-check.sh -- build mrb and run its `make check` on Debian 13 (trixie),
# in a chroot, to show that the tree builds against SUNDIALS 7 and SuiteSparse 7
# as well as against Debian 12's SUNDIALS 6 and SuiteSparse 5.
#
# Time (2 cores): the first run creates the trixie root with debootstrap and
# installs the build dependencies, about 3 minutes with a nearby mirror (some
# 2 GB on disk); every run then copies the source afresh and does autoreconf,
# configure, make and `make check` in the root, about 2 minutes.
#
# Usage, as root on Debian (or Ubuntu) with network access to a Debian mirror:
#   [SRC=dir] [JOBS=n] tools/debian13-check.sh [ROOT]
# ROOT  the chroot, default /var/tmp/mrb-trixie; reused when it exists
# SRC   the source tree, default the repository this script lives in; from a git
#       work tree the tracked and untracked-but-not-ignored files are copied with
#       their current contents, from any other directory everything but .git
# JOBS  make's parallelism, default 2
# The Debian mirror is the one the host's APT sources name (deb.debian.org if
# none).  Exits non-zero when any step fails.
set -eu
set -o pipefail

ROOT=${1:-/var/tmp/mrb-trixie}
SRC=${SRC:-$(cd "$(dirname "$0")/.." && pwd)}
JOBS=${JOBS:-2}
SUITE=trixie
BUILD=/build/mrb                     # the copy of the source, inside ROOT
MARK=/var/lib/mrb-debian13-root      # written once the root is complete

say() { printf '\n=== %s\n' "$*"; }
die() { printf 'debian13-check: %s\n' "$*" >&2; exit 1; }
now() { date +%s; }

[ "$(id -u)" -eq 0 ] || die "must run as root (debootstrap and chroot)"
[ -d "$SRC" ] || die "SRC '$SRC' is not a directory"
SRC=$(cd "$SRC" && pwd)
[ -f "$SRC/configure.ac" ] || die "SRC '$SRC' has no configure.ac"
case $ROOT in /*) ;; *) ROOT=$(pwd)/$ROOT ;; esac
[ "$ROOT" != / ] || die "ROOT must not be /"

# ---- the mirror: the first Debian archive (and security archive) that the
# host's APT sources name, in one-line or deb822 format ----------------------
apt_uris() {
    local f
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
        [ -f "$f" ] || continue
        sed -n -e 's/^[[:space:]]*deb[[:space:]]\{1,\}\(\[[^]]*\][[:space:]]\{1,\}\)\{0,1\}\([^[:space:]]\{1,\}\).*/\2/p' \
               -e 's/^[[:space:]]*URIs:[[:space:]]*//p' "$f"
    done | tr -s '[:blank:]' '\n' | sed 's,/*$,,' | grep -v '^$' || true
}
MIRROR=$(apt_uris | grep -E '^(https?|ftp)://.*/debian$' | head -n1 || true)
SECURITY=$(apt_uris | grep -E '^(https?|ftp)://.*/debian-security$' | head -n1 || true)
MIRROR=${MIRROR:-http://deb.debian.org/debian}
SECURITY=${SECURITY:-${MIRROR%/debian}/debian-security}

# ---- the packages: the list below plus those the tree's setup.sh installs ---
packages="build-essential autoconf automake libtool pkg-config flex bison
  libsuitesparse-dev libsundials-dev liblapack-dev libblas-dev libmatio-dev
  libarpack2-dev gnuplot-nox python3-scipy"
if [ -f "$SRC/setup.sh" ]; then
    packages="$packages $(sed -n '/^[[:space:]]*packages="/,/"/p' "$SRC/setup.sh" | sed 's/.*packages="//; s/"//g')"
fi
packages=$(printf '%s\n' $packages | sort -u | tr '\n' ' ')

# ---- mounts, undone on any exit ---------------------------------------------
mounted=""
cleanup() {
    local m
    for m in $mounted; do umount -l "$m" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM
mount_in_root() {   # mount_in_root TARGET mount-args...
    local t=$ROOT$1; shift
    mountpoint -q "$t" && return 0
    mount "$@" "$t"
    mounted="$t $mounted"
}
in_root() {
    env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 TERM="${TERM:-dumb}" \
        DEBIAN_FRONTEND=noninteractive chroot "$ROOT" "$@"
}

t_start=$(now)

# ---- 1. the root --------------------------------------------------------------
if [ ! -f "$ROOT$MARK" ]; then
    say "creating a Debian 13 ($SUITE) root in $ROOT from $MIRROR"
    t0=$(now)
    if ! command -v debootstrap >/dev/null 2>&1; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap
    fi
    mkdir -p "$ROOT"
    keyring=/usr/share/keyrings/debian-archive-keyring.gpg
    if [ -f "$keyring" ]; then
        debootstrap --variant=minbase --keyring="$keyring" "$SUITE" "$ROOT" "$MIRROR"
    else
        debootstrap --variant=minbase "$SUITE" "$ROOT" "$MIRROR"
    fi
    mkdir -p "$(dirname "$ROOT$MARK")"
    echo "debootstrap $SUITE $MIRROR $(date -u +%FT%TZ)" > "$ROOT$MARK"
    echo "debian13-check: root created in $(( $(now) - t0 )) s"
fi
cat > "$ROOT/etc/apt/sources.list" <<EOF
deb $MIRROR $SUITE main
deb $MIRROR $SUITE-updates main
deb $SECURITY $SUITE-security main
EOF
rm -f "$ROOT/etc/apt/sources.list.d/debian.sources"
cp -L /etc/resolv.conf "$ROOT/etc/resolv.conf" 2>/dev/null || true
printf '#!/bin/sh\nexit 101\n' > "$ROOT/usr/sbin/policy-rc.d"   # start no services
chmod 755 "$ROOT/usr/sbin/policy-rc.d"

mount_in_root /proc -t proc proc
[ -c "$ROOT/dev/null" ] || mount_in_root /dev --bind /dev

# ---- 2. the build dependencies ----------------------------------------------
missing=""
for p in $packages; do
    in_root dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    say "installing in the root:$missing"
    t0=$(now)
    in_root apt-get update -qq
    in_root apt-get install -y -qq --no-install-recommends $missing
    in_root apt-get clean
    echo "debian13-check: packages installed in $(( $(now) - t0 )) s"
fi

# ---- 3. the source, copied afresh -------------------------------------------
say "copying $SRC to $ROOT$BUILD"
rm -rf "$ROOT$BUILD"
mkdir -p "$ROOT$BUILD"
git_src() { git -c safe.directory="$SRC" -C "$SRC" "$@"; }
if command -v git >/dev/null 2>&1 && [ "$(git_src rev-parse --show-toplevel 2>/dev/null)" = "$SRC" ]; then
    # tracked files (as they are in the work tree, minus deleted ones) and
    # untracked files that .gitignore does not exclude
    git_src ls-files -z --cached --others --exclude-standard |
        while IFS= read -r -d '' f; do
            if [ -e "$SRC/$f" ] || [ -L "$SRC/$f" ]; then printf '%s\0' "$f"; fi
        done |
        tar -C "$SRC" --null --no-recursion -T - -cf - | tar -C "$ROOT$BUILD" -xf -
else
    tar -C "$SRC" --exclude=./.git -cf - . | tar -C "$ROOT$BUILD" -xf -
fi
echo "debian13-check: $(find "$ROOT$BUILD" -type f | wc -l) files"

# ---- 4. versions, build and check, inside the root ---------------------------
cat > "$ROOT/build/run.sh" <<'EOF'
#!/bin/sh
set -eu
versions() {
    echo "Debian:      $(cat /etc/debian_version)"
    echo "gcc:         $(gcc -dumpfullversion)"
    echo "SUNDIALS:    $(sed -n 's/^#define SUNDIALS_VERSION "\(.*\)"/\1/p' /usr/include/sundials/sundials_config.h)" \
         "(libsundials-dev $(dpkg-query -W -f='${Version}' libsundials-dev))"
    h=/usr/include/suitesparse/SuiteSparse_config.h
    v() { sed -n "s/^#define $1[[:space:]]\{1,\}\([0-9]\{1,\}\).*/\1/p" "$h" | head -n1; }
    echo "SuiteSparse: $(v SUITESPARSE_MAIN_VERSION).$(v SUITESPARSE_SUB_VERSION).$(v SUITESPARSE_SUBSUB_VERSION)" \
         "(libsuitesparse-dev $(dpkg-query -W -f='${Version}' libsuitesparse-dev))"
}
on_fail() {
    rc=$?
    if [ "$rc" -ne 0 ]; then
        for log in test-suite.log tests/*.log; do
            [ -f "$log" ] && grep -qE '^(FAIL|ERROR|XPASS)' "$log" && { echo "--- $log"; tail -n 60 "$log"; }
        done 2>/dev/null
        echo "debian13-check: FAILED in the root (exit $rc)"
    fi
}
trap on_fail EXIT
cd "$1"
versions
[ ! -f Makefile ] || make distclean >/dev/null 2>&1 || true
echo "=== autoreconf -fi";  autoreconf -fi
echo "=== ./configure";     ./configure
echo "=== make -j$2";       make -j"$2"
echo "=== make -j$2 check"; make -j"$2" check
versions
EOF
chmod 755 "$ROOT/build/run.sh"
say "building and checking in the root"
t0=$(now)
in_root /build/run.sh "$BUILD" "$JOBS"
echo "debian13-check: build and check took $(( $(now) - t0 )) s; all of it $(( $(now) - t_start )) s"
echo "debian13-check: OK on Debian $(cat "$ROOT/etc/debian_version")"
