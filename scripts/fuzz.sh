#!/usr/bin/env bash
# The short fuzz run of CI (tests/fuzz/README.md): builds the libFuzzer targets with clang, ASan and
# UBSan in build-fuzz, seeds them from the generator, and runs each for GB_FUZZ_SECONDS (default
# 20; 6 targets, so 2 minutes in all). Fails on any crash, sanitizer report, leak, timeout (1 s of
# CPU per input, GB_FUZZ_CPU_SECONDS; checked by the targets themselves) or out-of-memory (512 MiB).
# What a failing target found is in build-fuzz/fuzz-artifacts/.
#
#   scripts/fuzz.sh                      every target, GB_FUZZ_SECONDS each
#   scripts/fuzz.sh bake sample          only these
# The seed of the mutations comes from the commit, so a run can be repeated (GB_FUZZ_SEED overrides).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${GB_FUZZ_SECONDS:-20}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(inspect bake sample render load interp)
seed=${GB_FUZZ_SEED:-$(( 0x$(git rev-parse --short=7 HEAD 2>/dev/null || echo 1) ))}

# A build-fuzz configured from another source tree (a copy, a moved clone) would stop cmake: start it afresh.
if [ -f build-fuzz/CMakeCache.txt ] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$PWD" build-fuzz/CMakeCache.txt; then
  rm -rf build-fuzz
fi
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DGB_FUZZ=ON -DBUILD_TESTING=OFF -DGB_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_all gltf-bake-gen

# ASan keeps 256 MiB of freed memory in quarantine by default, and it counts in the 512 MiB of
# -rss_limit_mb: an input of 20000 nodes (regressions/sample/deep_chain, 16 MiB in the normal build)
# churned past the limit on one run in two. 64 MiB still catches a use after free of recent memory.
export ASAN_OPTIONS=${ASAN_OPTIONS:-quarantine_size_mb=64}
# UBSan prints only the line of a finding unless asked: CI's log is all there is of a run elsewhere.
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

seeds=build-fuzz/fuzz-seeds
rm -rf "$seeds" build-fuzz/fuzz-gen
ASAN_OPTIONS=detect_leaks=0 build-fuzz/gltf-bake-gen --out build-fuzz/fuzz-gen >/dev/null
python3 tests/fuzz/make_corpus.py build-fuzz/fuzz-gen "$seeds"

# Prints the pending finding of target $1 whose "known" text (a line of its sanitizer or libFuzzer
# report, e.g. the frame that allocates) the log $2 holds; fails when there is none.
known_finding() {
  local spec text
  for spec in tests/fuzz/pending/"$1"/*.json; do
    [ -e "$spec" ] || continue
    text=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("known", ""))' "$spec")
    if [ -n "$text" ] && grep -qF -- "$text" "$2"; then
      echo "${spec%.json}"
      return 0
    fi
  done
  return 1
}

passed=0
failed=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/fuzz-corpus/$t
  artifacts=build-fuzz/fuzz-artifacts/$t
  mkdir -p "$corpus" "$artifacts" "$seeds/$t"
  log=build-fuzz/fuzz-$t.log
  : >"$log"
  # The fast in-process targets take small inputs (libFuzzer cuts longer seeds to -max_len).
  case $t in load) max_len=16384 ;; interp) max_len=1024 ;; *) max_len=100000 ;; esac
  # The committed findings run first, each once and whole (their .input files are the fuzz inputs
  # as found, often longer than -max_len), then join the seeds.
  regressions=(tests/fuzz/regressions/"$t"/*.input)
  if [ -e "${regressions[0]}" ]; then
    # They are large (up to 600 KB, the fuzzing's inputs 100 KB): 30 s of CPU each under ASan.
    if ! GB_FUZZ_CPU_SECONDS=30 timeout -s KILL 600 build-fuzz/tests/fuzz/fuzz_"$t" -timeout=120 -rss_limit_mb=512 \
        -detect_leaks=1 "${regressions[@]}" >>"$log" 2>&1; then
      failed=$((failed + 1))
      echo "fuzz: $t FAILED on a committed regression (tests/fuzz/regressions/$t), the report:"
      grep -v '^#[0-9]' "$log" | tail -n 60
      continue
    fi
    cp "${regressions[@]}" "$seeds/$t/"
  fi
  # -timeout is wall-clock, so only a backstop for hangs: a process starved of CPU on a shared
  # machine passes 1 s on inputs that take 20 ms. The targets stop on 1 s of CPU themselves.
  # The outer timeout is the backstop's backstop: libFuzzer's timeout handler allocates inside a
  # signal handler and can deadlock on ASan's allocator lock when the alarm lands in malloc.
  if timeout -s KILL $((seconds + 300)) build-fuzz/tests/fuzz/fuzz_"$t" -max_total_time="$seconds" -timeout=30 \
      -rss_limit_mb=512 -seed="$seed" -max_len="$max_len" -detect_leaks=1 -dict=tests/fuzz/gltf.dict \
      -artifact_prefix="$artifacts/" -print_final_stats=1 "$corpus" "$seeds/$t" >>"$log" 2>&1; then
    passed=$((passed + 1))
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | head -n 1)
    echo "fuzz: $t: $runs inputs in ${seconds} s, corpus $(ls "$corpus" | wc -l), nothing found"
  elif known=$(known_finding "$t" "$log"); then
    # A finding already committed to tests/fuzz/pending (its fix belongs to someone else) does not
    # turn CI red; any other does.
    passed=$((passed + 1))
    echo "fuzz: $t: found again the known, unfixed $known (seed $seed); nothing new"
  else
    failed=$((failed + 1))
    echo "fuzz: $t FAILED (seed $seed); the input is in $artifacts, the report:"
    grep -v '^#[0-9]' "$log" | tail -n 60
  fi
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
