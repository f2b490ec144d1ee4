#!/usr/bin/env bash
# Build bench.cpp against the C++ headers of the `pin` wheel (Pinocchio 4.1, with cmeel-boost
# and cmeel-eigen 3.4.1: `pip install pin cmeel-eigen==3.4.1`), header-only, -O3 -march=native,
# and export the arm's model. `cargo xtask bench --against-pinocchio` calls it.
#   PYTHON=python3 URDF=... TIP=... FRAME=... OUT=target/pinocchio-bench bash build.sh
set -euo pipefail
SRC=$(cd "$(dirname "$0")" && pwd)
PY=${PYTHON:-python3}
: "${URDF:?}" "${TIP:?}" "${FRAME:?}" "${OUT:?}"
P=$("$PY" -c 'import sysconfig, os; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')
for f in "$P/include/pinocchio/algorithm/rnea.hpp" "$P/include/eigen3/Eigen/Core" "$P/include/boost/version.hpp"; do
  [ -e "$f" ] || { echo "missing $f: pip install pin cmeel-eigen==3.4.1" >&2; exit 1; }
done
mkdir -p "$OUT"
"$PY" "$SRC/export_model.py" "$URDF" "$TIP" "$FRAME" "$OUT/model.txt"
DEFS="-Wno-deprecated-declarations -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12"
"${CXX:-g++}" -std=c++17 -O3 -march=native -DNDEBUG $DEFS -I"$P/include" -I"$P/include/eigen3" -I"$P/include/pinocchio/deprecated" \
  "$SRC/bench.cpp" -o "$OUT/bench" -L"$P/lib" -Wl,-rpath,"$P/lib" -lboost_serialization
echo "built $OUT/bench ($("${CXX:-g++}" --version | head -1))"
