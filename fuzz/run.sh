#!/usr/bin/env bash
# Fuzzes the field-io readers, the scenario parser and the map journal reader: runs each target in
# fuzz/fuzz_targets (layout_toml, csv, mcap, scenario_toml, journal) for SECONDS (default 60) on
# the stable toolchain, with libFuzzer and no sanitizer
# (`cargo fuzz run -s none`; release build with debug assertions and overflow checks).
#
#   fuzz/run.sh 60
#
# Installs cargo-fuzz from crates.io if it is missing, writes seed inputs (small synthetic
# recordings and their layouts) to fuzz/seeds/ with `cargo run -p compactor-tools --bin fuzz_seeds`, the bundled
# scenarios (scenarios/*.toml, also with overrides after a NUL byte) and the journal kept in
# crates/compactor-cli/tests/data/journal/, keeps what the fuzzer finds in fuzz/corpus/<target>/
# and crash reproducers in fuzz/artifacts/<target>/.
# Exits 1 if any target crashed (keep the reproducer as a regression test, fuzz/README.md says
# where), 0 otherwise.
#
# Environment: FUZZ_TARGET_DIR (default fuzz/target) for the fuzz build; FUZZ_JOBS (default 1),
# targets run at a time; FUZZ_SEEDS_PROFILE (default release), the cargo profile of the seed
# generator (.ci/run gives `test`, whose build `cargo test` has made already); CARGO_TARGET_DIR
# as usual for the seed generator.
set -uo pipefail

secs="${1:-60}"
case "$secs" in
  '' | *[!0-9]*) echo "usage: fuzz/run.sh SECONDS" >&2; exit 2 ;;
esac
fuzz_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$fuzz_dir")"
target_dir="${FUZZ_TARGET_DIR:-$fuzz_dir/target}"
seeds_profile="${FUZZ_SEEDS_PROFILE:-release}"
jobs="${FUZZ_JOBS:-1}"
case "$jobs" in
  '' | *[!0-9]* | 0) echo "fuzz/run.sh: FUZZ_JOBS=$jobs: expected a count of 1 or more" >&2; exit 2 ;;
esac
cd "$root" || exit 2

if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz: installing cargo-fuzz" >&2
  cargo install cargo-fuzz --version 0.13.2 --locked || exit 2
fi
command -v c++ >/dev/null 2>&1 || { echo "fuzz: libfuzzer-sys needs a C++ compiler (c++)" >&2; exit 2; }

cargo run --quiet --profile "$seeds_profile" -p compactor-tools --bin fuzz_seeds -- "$fuzz_dir/seeds" || exit 2
# The scenario parser: the bundled scenarios, and each with overrides (after a NUL byte, one
# `key=value` a line). The journal reader: a small journal kept (and checked) by the CLI's tests.
mkdir -p "$fuzz_dir/seeds/scenario_toml" "$fuzz_dir/seeds/journal" || exit 2
for f in scenarios/*.toml; do
  b="$(basename "$f" .toml)"
  cp "$f" "$fuzz_dir/seeds/scenario_toml/$b.toml" || exit 2
  { cat "$f"; printf '\0f=54\nm_a=250\nk_p=inf\nload.mode=force\n'; } \
    >"$fuzz_dir/seeds/scenario_toml/$b-overrides.bin" || exit 2
done
cp crates/compactor-cli/tests/data/journal/*.jsonl "$fuzz_dir/seeds/journal/" || exit 2

# Built once, before the runs (which would otherwise wait on each other's build lock). cargo-fuzz
# compiles a release build as one codegen unit a crate (for ThinLTO's sake), so the large crates
# compile on one core; 16 units use both. The runs pass the same flags, or they would rebuild.
fuzz_flags=(-s none --codegen-units 16 --fuzz-dir "$fuzz_dir" --target-dir "$target_dir")
cargo fuzz build "${fuzz_flags[@]}" || exit 2

# One target, its output in its log; returns libFuzzer's exit status.
run_target() {
  local t="$1"
  mkdir -p "$fuzz_dir/corpus/$t" "$fuzz_dir/artifacts/$t"
  echo "fuzz: $t for ${secs} s" >&2
  cargo fuzz run "${fuzz_flags[@]}" "$t" \
    "$fuzz_dir/corpus/$t" "$fuzz_dir/seeds/$t" -- \
    -max_total_time="$secs" -timeout=20 -rss_limit_mb=4096 -max_len=262144 \
    -print_final_stats=1 >"$fuzz_dir/artifacts/$t.log" 2>&1
}

# FUZZ_JOBS targets at a time (libFuzzer runs one thread each), each for SECONDS all the same.
targets=(layout_toml csv mcap scenario_toml journal)
declare -A rcs
pids=()
for t in "${targets[@]}"; do
  run_target "$t" &
  pids+=("$!:$t")
  if [ "${#pids[@]}" -ge "$jobs" ]; then
    p="${pids[0]}"; pids=("${pids[@]:1}")
    wait "${p%%:*}"; rcs[${p#*:}]=$?
  fi
done
for p in "${pids[@]}"; do
  wait "${p%%:*}"; rcs[${p#*:}]=$?
done

status=0
summary=""
for t in "${targets[@]}"; do
  log="$fuzz_dir/artifacts/$t.log"
  rc="${rcs[$t]}"
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)"
  if [ "$rc" -ne 0 ]; then
    status=1
    # The panic and the reproduce line; not the input (libFuzzer prints it as a byte list).
    grep -v '^[[:space:]]*\[' "$log" | grep -v '^0x' | tail -n 40 | cut -c1-300 >&2
    summary+="$t: CRASH after ${execs:-?} executions (exit $rc), see $log and $fuzz_dir/artifacts/$t/"$'\n'
  else
    summary+="$t: ${execs:-?} executions in ${secs} s, no crash"$'\n'
  fi
done
printf '%s' "$summary"
exit "$status"
