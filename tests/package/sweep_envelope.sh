#!/bin/sh
# The installed binary draws the envelope: cmake --install into a scratch prefix, then the
# prefix's skyprune sweeps a 2 x 2 grid of branch diameter x approach speed over the installed
# paper_cut_45mm (2 s runs) and must find plot_envelope.py in PREFIX/share/skyprune/scripts and
# write envelope.png (a PNG file) beside results.csv; then it writes a run's replay.html and
# replay.glb with `skyprune view`. Needs python3-matplotlib (scripts/setup).
# Usage: sweep_envelope.sh BUILD_DIR WORK_DIR [CMAKE]
set -eu
build_dir=$1
work_dir=$2
cmake=${3:-cmake}

rm -rf "$work_dir"
mkdir -p "$work_dir"
prefix=$work_dir/prefix
echo "== install $build_dir into $prefix"
"$cmake" --install "$build_dir" --prefix "$prefix" > "$work_dir/install.log"
test -f "$prefix/share/skyprune/scripts/plot_envelope.py"

cat > "$work_dir/small_envelope.yaml" <<YAML
base: $prefix/share/skyprune/scenarios/paper_cut_45mm.yaml
seed: 1
grid:
  branch.diameter_m: [0.02, 0.045]
  mission.approach_speed_mps: [0.03, 0.1]
  duration_s: [2.0]
YAML
echo "== $prefix/bin/skyprune sweep (from a folder outside the tree)"
cd "$work_dir"
# (2 s runs end before their cuts do: their checks fail, the sweep exits 1; tee's status is kept.)
"$prefix/bin/skyprune" sweep small_envelope.yaml -j 2 --out "$work_dir/sweep" | tee "$work_dir/sweep.out"
grep -q "envelope figure: $work_dir/sweep/envelope.png" "$work_dir/sweep.out"
test -f "$work_dir/sweep/results.csv"
# A PNG starts with \x89 P N G.
head -c 4 "$work_dir/sweep/envelope.png" | od -An -c | grep -q "P   N   G"
echo "== envelope.png drawn by the installed script"

# The installed binary writes a run's replay with nothing beside it (the page and three.js are in
# the binary): a sweep run's folder, from outside the tree.
echo "== $prefix/bin/skyprune view --gltf of a sweep run"
"$prefix/bin/skyprune" view "$work_dir/sweep/runs/00000" --gltf
grep -q '"skyprune-replay"' "$work_dir/sweep/runs/00000/replay.html"
head -c 4 "$work_dir/sweep/runs/00000/replay.glb" | grep -q glTF
echo "== replay.html and replay.glb written by the installed binary"
