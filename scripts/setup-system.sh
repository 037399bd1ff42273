#!/bin/sh
# Make sure the system pieces skinrender needs are present: Python's venv and the Mesa
# libraries for offscreen OpenGL, and for the tests Debian's chromium (the batch's HTML
# report is checked in headless Chromium). Installs them with apt when run as root,
# otherwise prints the exact command (a missing chromium only skips those tests, so it
# does not fail the setup). Quiet and quick when everything is there already.
set -u
PYTHON=${PYTHON:-python3}
MESA="libosmesa6 libegl1 libegl-mesa0 libgl1-mesa-dri"

if ! command -v "$PYTHON" >/dev/null 2>&1; then
    echo "skinrender setup: $PYTHON not found; install it: sudo apt-get install python3 python3-venv" >&2
    exit 1
fi
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 10))'; then
    echo "skinrender setup: Python 3.10 or newer is needed, $PYTHON is $("$PYTHON" -V 2>&1)" >&2
    exit 1
fi

missing=""
"$PYTHON" -c 'import venv, ensurepip' 2>/dev/null || missing="python3-venv"
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
have_lib 'libOSMesa\.so' || missing="$missing libosmesa6"
have_lib 'libEGL\.so\.1' || missing="$missing libegl1"
have_lib 'libEGL_mesa\.so' || missing="$missing libegl-mesa0"
have_dri=""
for f in /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so /usr/lib64/dri/swrast_dri.so; do
    [ -e "$f" ] && have_dri=yes
done
[ -n "$have_dri" ] || missing="$missing libgl1-mesa-dri"
optional=""
command -v chromium >/dev/null 2>&1 || optional="chromium"
[ -z "$missing$optional" ] && exit 0

if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "skinrender setup: installing$missing $optional" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing $optional \
        >/dev/null && exit 0
    echo "skinrender setup: apt-get failed; run: apt-get install$missing $optional" >&2
    [ -z "$missing" ] && exit 0      # only the tests' browser: they skip without it
    exit 1
fi
if [ -z "$missing" ]; then
    echo "skinrender setup: the HTML report's tests need chromium (they skip without it):" >&2
    echo "    sudo apt-get install chromium" >&2
    exit 0
fi
echo "skinrender setup: missing system packages; install them with:" >&2
echo "    sudo apt-get install$missing $optional" >&2
exit 1
