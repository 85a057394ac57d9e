#!/usr/bin/env bash
# The Node-side checks of shardkit's glTF output: makes GLB/glTF files with the
# CLI (and a batch over ../shared/meshes where it exists), runs the Khronos glTF
# validator on them and on every GLB the Rust tests wrote (zero errors required), and
# loads the fragment files with three.js's GLTFLoader, checking the node count that the
# CLI reported. Needs node and npm (scripts/setup-node-tools.sh installs the rest).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-node-tools.sh
# The CLI of scripts/test.sh's workspace build (test profile: optimised, with debug
# assertions; the same features), so that no second build of it is made: a no-op after
# that run.
cargo test --workspace --all-features --test cli --no-run --quiet
target=${CARGO_TARGET_DIR:-target}
bin="$target/debug/shardkit"
out="$target/gltf-check"
rm -rf "$out"
mkdir -p "$out"

# name | arguments; each writes $out/<name>.glb (or .gltf) and its --json report.
while IFS='|' read -r name args; do
    # shellcheck disable=SC2086
    "$bin" fracture $args -o "$out/$name" --json > "$out/$name.json"
    nodes=$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1])).output_nodes)' "$out/$name.json")
    case "$name" in
        *.glb) node tools/gltf/load-three.mjs "$out/$name" "$nodes" ;;
    esac
done <<'CASES'
bunny-planar-100.glb|builtin:bunny --pieces 100 --seed 1 --colliders
torus-voronoi-20.glb|builtin:torus --method voronoi --pieces 20 --seed 2
cube-glass.glb|builtin:cube --method glass --pieces 30 --impact 0.1,-0.2,0.5 --normal 0,0,1
sphere-planar.gltf|builtin:sphere --pieces 12
CASES
"$bin" slice builtin:bunny -o "$out/bunny-slice.glb" > /dev/null
"$bin" repair builtin:box-with-hole -o "$out/box-repaired.glb" > /dev/null

shared=../shared/meshes
if [ -d "$shared" ]; then
    # Bad files fail (exit 1) by design; the clean ones' outputs are validated below.
    "$bin" fracture "$shared" -o "$out/batch" --pieces 6 > "$out/batch.txt" 2>&1 || true
    tail -n 1 "$out/batch.txt"
else
    echo "SKIP: $shared absent: no batch run"
fi

dirs=("$out")
if [ -d "$target/tmp" ]; then dirs+=("$target/tmp"); fi
if ! node tools/gltf/validate.mjs "${dirs[@]}" > "$out/validate.txt"; then
    grep -v '^ok' "$out/validate.txt"
    exit 1
fi
tail -n 1 "$out/validate.txt"
