#!/bin/sh
# A controller plugin from outside the tree, the way a user builds one:
#   1. cmake --install the build tree into a scratch prefix,
#   2. configure and build examples/pd_plugin against it (find_package(skyprune)),
#   3. run the INSTALLED skyprune's `check` of paper_step flying that plugin: exit 0 when its
#      checks pass.
# Usage: out_of_tree.sh BUILD_DIR SOURCE_DIR WORK_DIR [CMAKE [GENERATOR]]
set -eu
build_dir=$1
source_dir=$2
work_dir=$3
cmake=${4:-cmake}
generator=${5:-}

rm -rf "$work_dir"
mkdir -p "$work_dir"
prefix=$work_dir/prefix

echo "== install $build_dir into $prefix"
"$cmake" --install "$build_dir" --prefix "$prefix" > "$work_dir/install.log"

echo "== build examples/pd_plugin against it"
if [ -n "$generator" ]; then
  "$cmake" -S "$source_dir/examples/pd_plugin" -B "$work_dir/pd_build" -G "$generator" \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release
else
  "$cmake" -S "$source_dir/examples/pd_plugin" -B "$work_dir/pd_build" \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release
fi
"$cmake" --build "$work_dir/pd_build"
plugin=$work_dir/pd_build/libpd_controller.so
test -f "$plugin"

echo "== $prefix/bin/skyprune check paper_step with the plugin"
# From the source tree's scenarios, so that the scenario's relative robot file resolves.
"$prefix/bin/skyprune" check "$source_dir/scenarios/paper_step.yaml" \
  --set controller.type=plugin --set "controller.plugin=$plugin" --out "$work_dir/runs"
