#!/usr/bin/env bash
# Bounded fuzzing for CI (called by .ci/run when present).
#
# Builds every cargo-fuzz target, runs each for FUZZ_SECONDS (default 60) on a
# copy of the committed seed corpus (fuzz/corpus/<target>, never written to),
# and exits non-zero if any target finds a crash (panic, timeout, OOM).
# Prints the executions per second of each target at the end.
#
# Environment:
#   FUZZ_SECONDS    time per target in seconds (default 60)
#   FUZZ_TARGETS    space-separated subset of targets (default: all but
#                   FUZZ_SKIP)
#   FUZZ_SKIP       one target built but not run by default (default
#                   differential, the template for other implementations;
#                   empty: run every target)
#   FUZZ_SANITIZER  cargo-fuzz sanitizer (default none: the crate forbids
#                   unsafe code, and address sanitizer costs 3-8x throughput)
#   FUZZ_TIMEOUT    libFuzzer per-input timeout in seconds (default 60)
#   FUZZ_KEEP       if set, keep the work directory (corpus copies, logs)
#   FUZZ_TRACED     the targets built with libFuzzer's comparison tracing
#                   (default scene_json; the others are built with
#                   --no-trace-compares, see flags_for below)
#   FUZZ_LIBFUZZER  libFuzzer options for the untraced (structured) targets
#                   (default "-use_counters=0 -entropic=0 -reduce_inputs=0":
#                   edge coverage without hit counts, the plain schedule;
#                   docs/fuzzing.md, "Build flags and libFuzzer options")
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

SECONDS_PER_TARGET="${FUZZ_SECONDS:-60}"
SANITIZER="${FUZZ_SANITIZER:-none}"
TIMEOUT="${FUZZ_TIMEOUT:-60}"

# cargo-fuzz
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz: installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi

# Toolchain: a nightly if rustup has one, else the default toolchain with
# RUSTC_BOOTSTRAP=1 (cargo-fuzz needs unstable flags).
CARGO=(cargo)
nightly=""
if command -v rustup >/dev/null 2>&1; then
  toolchains="$(rustup toolchain list 2>/dev/null | awk '{print $1}')"
  nightly="$(printf '%s\n' "$toolchains" | grep -E '^nightly-[a-z0-9_]+-' | grep -vE '^nightly-[0-9]{4}-' | head -n1 || true)"
  if [ -z "$nightly" ]; then
    nightly="$(printf '%s\n' "$toolchains" | grep -E '^nightly' | head -n1 || true)"
  fi
fi
if [ -n "$nightly" ]; then
  CARGO=(cargo "+$nightly")
  echo "fuzz: toolchain $nightly"
else
  export RUSTC_BOOTSTRAP=1
  echo "fuzz: no nightly toolchain; default toolchain with RUSTC_BOOTSTRAP=1"
fi
"${CARGO[@]}" --version

# `differential` is a template for fuzzing other implementations (its
# linked candidate is expected to disagree somewhere): built, not run.
SKIP="${FUZZ_SKIP-differential}"
ALL_TARGETS="$("${CARGO[@]}" fuzz list | grep -vxF -e "${SKIP:-}" || true)"
TARGETS="${FUZZ_TARGETS:-$ALL_TARGETS}"
FLAGS=(-O -s "$SANITIZER")
# The structured targets decode their bytes into small integers in ranges
# (fuzz/src/inputs.rs), so the operands of the comparisons they run are
# computed values, not input bytes, and libFuzzer's comparison tracing buys
# them no coverage while costing half of their time (docs/fuzzing.md,
# "Build flags"); they are built without it, in a target directory of their
# own so that the two builds do not rebuild each other. `scene_json` parses
# text, where comparison operands are input bytes: it keeps the tracing.
TRACED="${FUZZ_TRACED:-scene_json}"
NOTRACE_DIR="fuzz/target/no-trace-compares"
# libFuzzer's own options per target (see FUZZ_LIBFUZZER above)
STRUCTURED_OPTIONS="${FUZZ_LIBFUZZER--use_counters=0 -entropic=0 -reduce_inputs=0}"
options_for() {
  if ! printf '%s\n' $TRACED | grep -qxF -e "$1"; then
    echo "$STRUCTURED_OPTIONS"
  fi
}
flags_for() {
  if printf '%s\n' $TRACED | grep -qxF -e "$1"; then
    echo "${FLAGS[*]}"
  else
    echo "${FLAGS[*]} --no-trace-compares --target-dir $NOTRACE_DIR"
  fi
}

echo "fuzz: building targets: $(echo $ALL_TARGETS)"
"${CARGO[@]}" fuzz build "${FLAGS[@]}"
"${CARGO[@]}" fuzz build "${FLAGS[@]}" --no-trace-compares --target-dir "$NOTRACE_DIR"

WORK="$(mktemp -d "${TMPDIR:-/tmp}/penumbra-fuzz.XXXXXX")"
cleanup() {
  if [ -z "${FUZZ_KEEP:-}" ] && [ "${failed:-0}" -eq 0 ]; then
    rm -rf "$WORK"
  else
    echo "fuzz: work directory kept: $WORK"
  fi
}
trap cleanup EXIT

failed=0
summary=()
for t in $TARGETS; do
  mkdir -p "$WORK/corpus/$t" "$WORK/artifacts/$t"
  if [ -d "fuzz/corpus/$t" ]; then
    cp -R "fuzz/corpus/$t/." "$WORK/corpus/$t/"
  fi
  extra=()
  if [ -f "fuzz/$t.dict" ]; then
    extra+=("-dict=fuzz/$t.dict")
  fi
  log="$WORK/$t.log"
  echo "fuzz: running $t for ${SECONDS_PER_TARGET}s"
  rc=0
  read -r -a tflags <<<"$(flags_for "$t")"
  read -r -a options <<<"$(options_for "$t")"
  if [ "${#options[@]}" -gt 0 ]; then
    extra+=("${options[@]}")
  fi
  "${CARGO[@]}" fuzz run "${tflags[@]}" "$t" "$WORK/corpus/$t" -- \
    -max_total_time="$SECONDS_PER_TARGET" -timeout="$TIMEOUT" -rss_limit_mb=4096 \
    -print_final_stats=1 -artifact_prefix="$WORK/artifacts/$t/" "${extra[@]}" \
    >"$log" 2>&1 || rc=$?
  execs="$(grep -E '^stat::average_exec_per_sec:' "$log" | tail -n1 | awk '{print $2}')"
  if [ -z "$execs" ]; then
    execs="$(grep -E '(DONE|pulse)' "$log" | tail -n1 | sed -nE 's/.*exec\/s: ([0-9]+).*/\1/p')"
  fi
  runs="$(grep -E '^stat::number_of_executed_units:' "$log" | tail -n1 | awk '{print $2}')"
  crashes="$(find "$WORK/artifacts/$t" -type f | sort)"
  if [ "$rc" -ne 0 ] || [ -n "$crashes" ]; then
    failed=1
    summary+=("$t: FAILED (exit $rc), exec/s ${execs:-?}")
    echo "fuzz: $t FAILED (exit $rc); the failure:"
    grep -A2 -E '^==== penumbra-fuzz input|panicked at' "$log" | head -n 40 || true
    echo "fuzz: libFuzzer's report:"
    grep -E '^(==[0-9]+== ERROR|SUMMARY|artifact_prefix|Base64)' "$log" || tail -n 30 "$log"
    for f in $crashes; do
      echo "fuzz: crashing input $f ($(wc -c <"$f") bytes), hex:"
      od -An -tx1 -v "$f" | tr -d ' \n' | fold -w 120
      echo
      echo "fuzz: replay with: cargo fuzz run ${tflags[*]} $t <file>; save it as fuzz/regressions/$t-<name>"
    done
  else
    summary+=("$t: ok, ${runs:-?} runs, exec/s ${execs:-?}")
  fi
done

echo "fuzz: summary (${SECONDS_PER_TARGET}s per target)"
for line in "${summary[@]}"; do
  echo "  $line"
done
if [ "$failed" -ne 0 ]; then
  echo "fuzz: a target found a crash" >&2
  exit 1
fi
