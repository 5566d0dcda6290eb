#!/usr/bin/env bash
# Installs what is missing, then builds and tests in three build trees, each through CTest:
#   release  build/       GCC, Release, warnings as errors: every unit and integration test.
#   san      build-san/   clang, AddressSanitizer + UndefinedBehaviorSanitizer (any finding fails its test)
#                         and libFuzzer instrumentation: the unit and integration tests again, then a bounded
#                         fuzz pass of every reader of user files (label fuzz, AIDA_FUZZ_SECONDS per target).
#   tsan     build-tsan/  clang, ThreadSanitizer: the DDS publisher's writer-thread test (label dds).
# AIDA_TEST_STAGES picks stages (default "release san tsan"); the first failing stage stops the script with
# its exit status (later stages do not run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
stages=${AIDA_TEST_STAGES:-release san tsan}
jobs=$(nproc)
fuzz_seconds=${AIDA_FUZZ_SECONDS:-20}
source_dir=$(pwd)
export AIDA_SOURCE_DIR="$source_dir"
# Sanitizers: stop at the first finding (UBSan's checks are recoverable by default and would only print);
# leaks inside the uninstrumented libraries we call (SUMO, Cyclone DDS, FOX) are theirs, not ours.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$source_dir/tests/sanitizers/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$source_dir/tests/sanitizers/tsan.supp"

stage() { echo "== test.sh: $1 ($(date -u +%H:%M:%S))"; }

for s in $stages; do
  case "$s" in
    release)
      stage "release build and tests"
      cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
      cmake --build build --parallel "$jobs"
      ctest --test-dir build --output-on-failure --parallel "$jobs" --timeout 900
      ;;
    san)
      stage "ASan + UBSan build, tests and fuzz pass"
      CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DAIDA_SANITIZE=ON -DAIDA_FUZZ=ON -DAIDA_FUZZ_SECONDS="$fuzz_seconds" -DAIDA_WERROR=OFF \
        -DAIDA_BUILD_BENCHMARKS=OFF >/dev/null
      cmake --build build-san --parallel "$jobs"
      # Not repeated here: the end-to-end protocol runs (aida paper, the IDM recovery studies), which run the
      # same readers, trainers and evaluators as the smaller integration tests but 10x slower under ASan,
      # the same protocol on Slurm (its sweep and refusal tests do run here), and the DDS wall-time comparison,
      # which means nothing in a sanitizer build.
      ctest --test-dir build-san --output-on-failure --parallel "$jobs" --timeout 1800 -LE fuzz \
        -E '^(AidaCli\.Paper|SlurmCluster\.Paper|IdmRecovery\.|DdsStreaming\.StoppedOrKilled)'
      ctest --test-dir build-san --output-on-failure --parallel "$jobs" -L fuzz
      ;;
    tsan)
      stage "ThreadSanitizer build and DDS publisher test"
      CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DAIDA_TSAN=ON -DAIDA_WERROR=OFF -DAIDA_BUILD_BENCHMARKS=OFF >/dev/null
      cmake --build build-tsan --parallel "$jobs" --target dds_publisher_test
      ctest --test-dir build-tsan --output-on-failure --timeout 600 -R '^DdsPublisher\.'
      ;;
    *)
      echo "test.sh: unknown stage '$s' (release, san, tsan)" >&2
      exit 2
      ;;
  esac
done
