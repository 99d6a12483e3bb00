#!/usr/bin/env bash
# The short fuzz run of CI (tests/fuzz/README.md): builds the libFuzzer targets with clang, ASan and
# UBSan in build-fuzz, seeds them from the generator, and runs each for GB_FUZZ_SECONDS (default
# 20; 4 targets, so 80 s in all). Fails on any crash, sanitizer report, leak, timeout (1 s per
# input) or out-of-memory (512 MiB). What a failing target found is in build-fuzz/fuzz-artifacts/.
#
#   scripts/fuzz.sh                      every target, GB_FUZZ_SECONDS each
#   scripts/fuzz.sh bake sample          only these
# The seed of the mutations comes from the commit, so a run can be repeated (GB_FUZZ_SEED overrides).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${GB_FUZZ_SECONDS:-20}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(inspect bake sample render)
seed=${GB_FUZZ_SEED:-$(( 0x$(git rev-parse --short=7 HEAD 2>/dev/null || echo 1) ))}

cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DGB_FUZZ=ON -DBUILD_TESTING=OFF -DGB_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_all gltf-bake-gen

seeds=build-fuzz/fuzz-seeds
rm -rf "$seeds" build-fuzz/fuzz-gen
ASAN_OPTIONS=detect_leaks=0 build-fuzz/gltf-bake-gen --out build-fuzz/fuzz-gen >/dev/null
python3 tests/fuzz/make_corpus.py build-fuzz/fuzz-gen "$seeds"

passed=0
failed=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/fuzz-corpus/$t
  artifacts=build-fuzz/fuzz-artifacts/$t
  mkdir -p "$corpus" "$artifacts" "$seeds/$t"
  # The committed findings run first, as seeds (their .input files are the fuzz inputs as found).
  for f in tests/fuzz/regressions/"$t"/*.input; do [ -e "$f" ] && cp "$f" "$seeds/$t/"; done
  log=build-fuzz/fuzz-$t.log
  # Leaks are looked for in a second pass over the corpus (each input once): while one leak is known
  # (driver.cpp), checking during the run would scan the heap after every input.
  # The outer timeout is a backstop: libFuzzer's timeout handler allocates inside a signal handler and
  # can deadlock on ASan's allocator lock when the alarm lands in malloc.
  if timeout -s KILL $((seconds + 240)) build-fuzz/tests/fuzz/fuzz_"$t" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=512 -seed="$seed" \
      -max_len=100000 -detect_leaks=0 -dict=tests/fuzz/gltf.dict -artifact_prefix="$artifacts/" -print_final_stats=1 \
      "$corpus" "$seeds/$t" >"$log" 2>&1 &&
    timeout -s KILL 600 build-fuzz/tests/fuzz/fuzz_"$t" -runs=0 -timeout=5 -rss_limit_mb=512 -detect_leaks=1 \
      -artifact_prefix="$artifacts/" "$corpus" "$seeds/$t" >>"$log" 2>&1; then
    passed=$((passed + 1))
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | head -n 1)
    echo "fuzz: $t: $runs inputs in ${seconds} s, corpus $(ls "$corpus" | wc -l), nothing found"
  else
    failed=$((failed + 1))
    echo "fuzz: $t FAILED (seed $seed); the input is in $artifacts, the report:"
    grep -v '^#[0-9]' "$log" | tail -n 60
  fi
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
