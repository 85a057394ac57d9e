#!/usr/bin/env bash
# The Python package and the Blender add-on (issue 16), from a fresh machine with a Rust
# toolchain and Python 3.9+ (and root for apt-get, where Blender is missing):
#   1. a venv in crates/shardkit-py/target/py-venv (the system Python is PEP 668
#      managed: nothing is installed into it), with `pip install ./crates/shardkit-py
#      pytest numpy trimesh` (maturin builds the extension, release);
#   2. pytest on crates/shardkit-py/tests (no test run counts as a failure);
#   3. the abi3 wheel (pip wheel, into crates/shardkit-py/target/wheels), for Blender;
#   4. Debian's `blender` and `python3-numpy` by apt-get, if `blender` is missing;
#   5. the headless Blender test, blender/tests/test_addon.py: on the add-on's folder with
#      that wheel, then on the zip users install (crates/shardkit-py/target/
#      shardkit_fracture.zip: the add-on with the wheel in its wheels/ folder), installed
#      into a temporary user scripts folder.
# The venv lives in the crate's own (git-ignored) target folder, not the workspace's.
# Environment: SKIP_BLENDER=1 leaves out 4 and 5; PYTHON=python3.x picks the interpreter.
set -euo pipefail
cd "$(dirname "$0")/.."
crate=crates/shardkit-py
venv=$crate/target/py-venv
python=${PYTHON:-python3}
total_start=$(date +%s.%N)
stage_start=$total_start
say() { echo "== $*"; }
took() {
  local now
  now=$(date +%s.%N)
  printf '== %s: %s s\n' "$1" "$(awk -v a="$now" -v b="$stage_start" 'BEGIN { printf "%.1f", a - b }')"
  stage_start=$now
}

if [ ! -x "$venv/bin/python" ]; then
  say "python3 -m venv $venv"
  mkdir -p "$crate/target"
  "$python" -m venv "$venv"
  "$venv/bin/pip" install -q --upgrade pip
fi
say "pip install ./$crate pytest numpy trimesh"
# Two build jobs: the machine is shared.
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-2} nice "$venv/bin/pip" install -q "./$crate" pytest numpy trimesh
took "install"

say "pytest $crate/tests"
set +e
"$venv/bin/python" -m pytest -q -p no:cacheprovider "$crate/tests"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  say "pytest ran no test"
  exit 1
elif [ "$rc" -ne 0 ]; then
  say "pytest failed ($rc)"
  exit "$rc"
fi
took "pytest"

if [ "${SKIP_BLENDER:-0}" = "1" ]; then
  say "SKIP_BLENDER=1: the Blender add-on is not tested"
  exit 0
fi

say "pip wheel ./$crate"
rm -f "$crate"/target/wheels/shardkit-*.whl
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-2} nice "$venv/bin/pip" wheel -q --no-deps -w "$crate/target/wheels" "./$crate"
wheel=$(ls "$crate"/target/wheels/shardkit-*.whl | head -n 1)
echo "$wheel"
zip=$crate/target/shardkit_fracture.zip
"$venv/bin/python" - "$wheel" "$zip" <<'PY'
import os, sys, zipfile
wheel, out = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
    for name in sorted(os.listdir("blender/shardkit_fracture")):
        if name.endswith(".py"):
            z.write(os.path.join("blender/shardkit_fracture", name), f"shardkit_fracture/{name}")
    z.write(wheel, f"shardkit_fracture/wheels/{os.path.basename(wheel)}")
print(out)
PY
took "wheel and add-on zip"

if ! command -v blender >/dev/null; then
  say "apt-get install blender python3-numpy (a few minutes)"
  ./scripts/setup-debian.sh blender python3-numpy
  took "apt-get"
fi

say "blender -b --factory-startup --python blender/tests/test_addon.py"
SHARDKIT_WHEEL="$PWD/$wheel" blender -b --factory-startup --python-exit-code 1 \
  --python blender/tests/test_addon.py
took "blender (add-on folder)"
say "blender: the add-on installed from $zip"
scripts_dir=$(mktemp -d)
trap 'rm -rf "$scripts_dir"' EXIT
BLENDER_USER_SCRIPTS=$scripts_dir blender -b --factory-startup --python-exit-code 1 \
  --python blender/tests/test_addon.py -- --zip "$zip"
took "blender (zip)"
printf '== all Python and Blender tests passed in %s s\n' "$(awk -v a="$(date +%s.%N)" -v b="$total_start" 'BEGIN { printf "%.1f", a - b }')"
