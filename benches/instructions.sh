#!/usr/bin/env bash
# Instructions per agent-tick of `appraise bench`, for the paper's profile
# (profiles/paper), profiles/lively and the default profile: callgrind
# counts a run of 100 ticks and one of 200, and the difference over the
# extra agent-ticks is the tick's cost, start-up and loading cancelled out.
# Instruction counts repeat on a shared machine where timings do not; this
# reports them and fails on no figure (it is a record in CI's log, not a
# timed test).
#
# usage: benches/instructions.sh [BIN]   (default target/release/appraise)
# AGENTS (default 2000) sets the agents per run; the figure is the same per
# agent-tick at any count, 10,000 included.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/appraise}
agents=${AGENTS:-2000}
if ! command -v valgrind >/dev/null; then
  echo "instructions: valgrind not found, skipped"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Total instructions of one run: callgrind's `totals:` line.
count() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$bin" bench "$@" >/dev/null 2>&1
  sed -n 's/^totals: \([0-9]*\).*/\1/p' "$tmp/out"
}
for profile in "profiles/paper" "profiles/lively" "default"; do
  args=(--agents "$agents")
  [ "$profile" = default ] || args+=(--profile "$profile")
  short=$(count "${args[@]}" --ticks 100)
  long=$(count "${args[@]}" --ticks 200)
  awk -v a="$short" -v b="$long" -v n=$((100 * agents)) -v p="$profile" \
    'BEGIN { printf "instructions per agent-tick (%s): %.1f\n", p, (b - a) / n }'
done
