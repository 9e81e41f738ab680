#!/usr/bin/env bash
# Makes (or reuses) the venv of generate.sh, bench/peers/pinocchio/.venv, with the
# pinned Pinocchio and example-robot-data from PyPI, and prints where the wheel's
# C++ lives: the cmeel prefix (what PINOCCHIO_PREFIX means to bench/build.rs),
# its include and lib directories and Pinocchio's shared libraries. Then the
# bench's `pinocchio` feature builds against it:
#
#   bench/peers/pinocchio/bench.sh
#   cargo bench -p bench --features pinocchio --bench pinocchio
#
# A prefix elsewhere (another venv, a conda or source install with the same
# layout: include/pinocchio, include/eigen3, include/boost, lib/libpinocchio_*.so):
#
#   PINOCCHIO_PREFIX=/path/to/prefix cargo bench -p bench --features pinocchio --bench pinocchio
#
# With --builds, also compiles builds.cpp three ways (the wheel's own compiled
# instantiations, the harness's -march=native build, the header templates without
# -march) and times crba, rnea and aba with each on the UR5, the Panda and TALOS
# (about 10 minutes of compiling).
set -euo pipefail

PIN_VERSION=4.1.0
ROBOTS_VERSION=6.0.0
# Headers the wheel was built against but does not ship (its "build" extras):
# Eigen (Pinocchio's headers include it) and urdfdom_headers (its URDF parser's).
EIGEN_VERSION=3.4.1
URDFDOM_HEADERS_VERSION=3.0.0

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
# shellcheck source=../venv.sh
. "$here/../venv.sh"
pinned_venv "$venv" "pin==$PIN_VERSION" "example-robot-data==$ROBOTS_VERSION" \
    "cmeel-eigen==$EIGEN_VERSION" "cmeel-urdfdom-headers==$URDFDOM_HEADERS_VERSION"

prefix="$(ls -d "$venv"/lib/python3.*/site-packages/cmeel.prefix | sort | tail -n 1)"
[ -d "$prefix/include/pinocchio" ] || { echo "no include/pinocchio under $prefix" >&2; exit 1; }

echo "PINOCCHIO_PREFIX=$prefix"
echo "include: $prefix/include $prefix/include/eigen3 $prefix/include/urdfdom_headers $prefix/include/urdfdom"
echo "lib:     $prefix/lib"
echo "libs:    $(cd "$prefix/lib" && ls libpinocchio_*.so* 2>/dev/null | tr '\n' ' ')"

if [ "${1:-}" = "--builds" ]; then
    root="$(cd "$here/../../.." && pwd)"
    urdf="$root/model-gen/tests/fixtures/pinocchio/urdf"
    out="$(mktemp -d)"
    common=(-std=c++17 -O3 -DNDEBUG -I"$prefix/include" -I"$prefix/include/eigen3"
        -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom"
        -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
        -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
        -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0)
    libs=(-L"$prefix/lib" -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -Wl,-rpath,"$prefix/lib")
    cxx="${CXX:-c++}"
    "$cxx" "${common[@]}" -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION "$here/builds.cpp" -o "$out/lib" "${libs[@]}"
    "$cxx" "${common[@]}" -march=native -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1 "$here/builds.cpp" -o "$out/native" "${libs[@]}"
    "$cxx" "${common[@]}" "$here/builds.cpp" -o "$out/generic" "${libs[@]}"
    for b in lib native generic lib native generic; do
        echo "== $b"
        "$out/$b" "$urdf/ur_description__ur5_robot.urdf" "$urdf/panda_description__panda__no_mimic.urdf" \
            "$urdf/talos_data__talos_reduced__no_mimic.urdf" 2>/dev/null
    done
    rm -rf "$out"
fi
