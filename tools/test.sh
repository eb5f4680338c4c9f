#!/usr/bin/env bash
# Installs, builds and runs every test; CI runs exactly this (.ci/run). Four legs, in order,
# each in its own build folder, stopping at the first failure (docs/CI.md):
#   main      build/       Release, Vulkan (lavapipe where there is no GPU, the Khronos
#                          validation layer on), warnings as errors: the whole CTest suite
#   cpu       build-cpu/   -DANYRIG_VULKAN=OFF: the suite without the Vulkan backend, less four
#                          long tests that use no Vulkan (long_no_vulkan below)
#   sanitize  build-asan/  clang -O1, AddressSanitizer + UndefinedBehaviorSanitizer, halting at
#                          the first error, leaks of the Vulkan layer/loader and fontconfig
#                          suppressed by name (tests/sanitizer/lsan.supp): the suite less two
#                          long computations (long_computation below)
#   fuzz      build-fuzz/  clang + libFuzzer: each reader's fuzz target (BVH, glTF, model) from the seed
#                          corpus that fuzz_corpus writes, a fixed seed and a fixed number of runs, so a
#                          clean clone explores the same inputs each time (FUZZ_RUNS=-1 FUZZ_SECONDS=600
#                          explores afresh for ten minutes a reader: docs/CI.md)
# Arguments name legs to run (default: main cpu sanitize fuzz), e.g. `bash tools/test.sh sanitize`.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)
legs=("$@")
((${#legs[@]})) || legs=(main cpu sanitize fuzz)
fuzz_seconds=${FUZZ_SECONDS:-300}  # a cap; the runs below end each reader first on this machine
declare -A fuzz_runs=([bvh]=300000 [gltf]=30000 [model]=30000)  # about a minute each, side by side
[ -n "${FUZZ_RUNS:-}" ] && fuzz_runs=([bvh]=$FUZZ_RUNS [gltf]=$FUZZ_RUNS [model]=$FUZZ_RUNS)

leg() { echo; echo "=== test.sh: $1 ($(date +%T))"; }
run_suite() { ctest --test-dir "$1" --output-on-failure -j"$jobs" --timeout 900 "${@:2}"; }
# Not in the cpu leg (the main and sanitize legs run them): the real clients (Blender, Chromium,
# Node), the five-seed CMU quality table and the paper's figures from the command line, which
# use no Vulkan and take minutes
long_no_vulkan='^(BlenderImport|GltfClients|CmuWalks\.SplitBySubjectMeanPoseErrorOverFiveSeeds|Reproduce\.CommandLineWritesJsonAndPlots)$'
# Not in the sanitize leg: the two of those that only compute (the five-seed table, the paper's
# tables from the command line: 85 and 120 s under ASan), and three of the paper's tables in
# process (39 s each under ASan; Reproduce.FiguresArePngs stays and runs the same experiments and
# plots under the sanitizers), whose code the rest of the suite runs under the sanitizers too;
# the clients stay, as they drive the writers end to end
long_computation='^(CmuWalks\.SplitBySubjectMeanPoseErrorOverFiveSeeds|Reproduce\.(CommandLineWritesJsonAndPlots|EveryTableIsCompleteAndFinite|ClustersWithoutTheCurveFitBetterThanAllPoints|ThePapersOtherOrderings))$'


for l in "${legs[@]}"; do
  case $l in
    main)
      leg "main: Release, Vulkan, -Werror (build/)"
      bash tools/setup.sh -DANYRIG_WERROR=ON
      run_suite build
      ;;
    cpu)
      leg "cpu: -DANYRIG_VULKAN=OFF (build-cpu/)"
      cmake -S . -B build-cpu -DCMAKE_BUILD_TYPE=Release -DANYRIG_VULKAN=OFF -DANYRIG_BENCH=OFF \
            -DANYRIG_WERROR=ON >/dev/null
      cmake --build build-cpu -j"$jobs"
      run_suite build-cpu -E "$long_no_vulkan"
      ;;
    sanitize)
      leg "sanitize: ASan + UBSan (build-asan/)"
      export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
      export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
      export LSAN_OPTIONS=suppressions=$root/tests/sanitizer/lsan.supp:print_suppressions=0
      # clang at -O1: GCC at -O3 had built a fifth of the suite with ASan after 16 minutes on this
      # machine (Eigen's templates); clang at -O1 builds it in about ten; ASan's advice is -O1
      cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
            -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DANYRIG_SANITIZE=ON -DANYRIG_BENCH=OFF >/dev/null
      cmake --build build-asan -j"$jobs"
      run_suite build-asan -E "$long_computation"
      unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
      ;;
    fuzz)
      leg "fuzz: libFuzzer, runs bvh ${fuzz_runs[bvh]} gltf ${fuzz_runs[gltf]} model ${fuzz_runs[model]}, at most ${fuzz_seconds} s a reader (build-fuzz/)"
      cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DANYRIG_FUZZ=ON \
            -DANYRIG_TESTS=OFF -DANYRIG_BENCH=OFF -DANYRIG_VULKAN=OFF >/dev/null
      cmake --build build-fuzz -j"$jobs" --target fuzz_corpus fuzz_bvh fuzz_gltf fuzz_model
      build-fuzz/fuzz_corpus build-fuzz/seed
      pids=()
      readers=(bvh gltf model)
      for r in "${readers[@]}"; do  # the readers run side by side
        # a fixed run starts from the seeds alone, as on a clean clone; an open one keeps what it found
        [ "${fuzz_runs[$r]}" != -1 ] && rm -rf "build-fuzz/corpus/$r"
        mkdir -p "build-fuzz/corpus/$r" "build-fuzz/crashes/$r"
        dirs=("build-fuzz/corpus/$r" "build-fuzz/seed/$r")
        [ -d "tests/fuzz/regressions/$r" ] && dirs+=("tests/fuzz/regressions/$r")
        build-fuzz/fuzz_$r -seed=1 -runs="${fuzz_runs[$r]}" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 \
          $([ -f "tests/fuzz/$r.dict" ] && echo "-dict=tests/fuzz/$r.dict") -artifact_prefix="build-fuzz/crashes/$r/" -print_final_stats=1 \
          "${dirs[@]}" >"build-fuzz/fuzz_$r.log" 2>&1 &
        pids+=($!)
      done
      failed=0
      for i in "${!readers[@]}"; do
        r=${readers[$i]}
        if wait "${pids[$i]}"; then
          grep -E "^stat::number_of_executed_units|^#[0-9]+ *DONE" "build-fuzz/fuzz_$r.log" | tail -2
        else
          failed=1
          tail -60 "build-fuzz/fuzz_$r.log"
          echo "test.sh: fuzz_$r found a failing input in build-fuzz/crashes/$r/: add it to" \
               "tests/fuzz/regressions/$r/ (a test replays it) and fix the reader"
        fi
      done
      ((failed == 0))
      ;;
    *)
      echo "test.sh: unknown leg '$l' (main, cpu, sanitize, fuzz)" >&2
      exit 2
      ;;
  esac
done
echo "=== test.sh: all legs passed ($(date +%T))"
