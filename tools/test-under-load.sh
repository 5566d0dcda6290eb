#!/usr/bin/env bash
# Runs the release test suite N times (default 3) while stress-ng keeps every core busy, to show that no
# test depends on an idle machine (timing tests compare against a baseline taken under the same load).
# Prints one line per run and exits non-zero if any run failed. Uses the release build of tools/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)"
export AIDA_SOURCE_DIR="$(pwd)"
failed=0
for i in $(seq 1 "$runs"); do
  stress-ng --cpu "$(nproc)" --timeout 3600s --quiet &
  stress=$!
  start=$(date +%s)
  if ctest --test-dir build --parallel "$(nproc)" --timeout 900 --output-on-failure > "build/under-load-$i.log" 2>&1; then result=passed; else result=FAILED; failed=1; fi
  kill "$stress"; wait "$stress" 2>/dev/null || true
  echo "under load run $i/$runs: $result in $(( $(date +%s) - start )) s ($(grep -o '[0-9]*% tests passed, [0-9]* tests failed out of [0-9]*' "build/under-load-$i.log"))"
done
exit "$failed"
