#!/usr/bin/env bash
# Fetches MuJoCo 3.17.0's shared library for hand-sim's `mujoco` feature.
#
# The library comes from the `mujoco==3.17.0` Python wheel (a registry package, so this works
# where only PyPI is reachable); nothing is installed into Python. It lands in
# target/mujoco-3.17.0/lib/ under the workspace root, and the script prints the two export
# lines the build and the run need:
#
#   eval "$(crates/hand-sim/tools/fetch_mujoco.sh)"
#   cargo test -p hand-sim --features mujoco
#
# Progress goes to stderr; only the export lines go to stdout. Run it again: it does nothing
# when the library is already there.
set -euo pipefail

VERSION=3.17.0
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
dest="$root/target/mujoco-$VERSION"
lib="$dest/lib"

if [ ! -f "$lib/libmujoco.so.$VERSION" ]; then
    python="${PYTHON:-python3}"
    if ! command -v "$python" >/dev/null; then
        echo "fetch_mujoco.sh: needs python3 with pip to download the mujoco==$VERSION wheel" >&2
        exit 1
    fi
    wheel_dir="$dest/wheel"
    mkdir -p "$wheel_dir" "$lib"
    echo "fetch_mujoco.sh: downloading the mujoco==$VERSION wheel into $wheel_dir" >&2
    "$python" -m pip download --quiet --no-deps --only-binary=:all: \
        --dest "$wheel_dir" "mujoco==$VERSION" >&2
    wheel="$(ls "$wheel_dir"/mujoco-"$VERSION"-*.whl | head -n 1)"
    # A wheel is a zip; Python's zipfile needs no unzip binary. Write to a temporary name and
    # rename, so that a kill leaves either no library or the whole one.
    "$python" - "$wheel" "$lib" "$VERSION" <<'PY'
import os, sys, zipfile
wheel, lib, version = sys.argv[1:4]
name = f"mujoco/libmujoco.so.{version}"
with zipfile.ZipFile(wheel) as z:
    if name not in z.namelist():
        sys.exit(f"fetch_mujoco.sh: {wheel} has no {name}")
    tmp = os.path.join(lib, f"libmujoco.so.{version}.part")
    with z.open(name) as src, open(tmp, "wb") as dst:
        dst.write(src.read())
    os.replace(tmp, os.path.join(lib, f"libmujoco.so.{version}"))
PY
fi
# The linker looks for libmujoco.so; the library's soname is libmujoco.so.3.17.0.
ln -sf "libmujoco.so.$VERSION" "$lib/libmujoco.so"
echo "fetch_mujoco.sh: MuJoCo $VERSION in $lib" >&2
echo "export MUJOCO_DYNAMIC_LINK_DIR=\"$lib\""
echo "export LD_LIBRARY_PATH=\"$lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}\""
