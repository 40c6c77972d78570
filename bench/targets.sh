#!/usr/bin/env bash
# Every speed target of bench/README.md measured in one run, one after the other:
#  1. the core sets (qp_bench_core): all of it on random200, (8,6,4,10), large20 and
#     (100,100,100,100), each patch in turn and each patch five times in a row, default threads
#     and one thread;
#  2. the decomposition search of a 16-sided patch with sides of 125, and the whole CLI call;
#  3. 5,000 random patches through `quadpatch batch` (2 threads and one), best of three;
#  4. HTTP: bench/http_load.sh (small patches against /healthz on the same server);
#  5. with REF_HARNESS set (the reference timing harness, built outside the project; see
#     README), the reference on the same sets, both ways.
# Usage: bench/targets.sh [BIN_DIR] [FIVE_THOUSAND_FILE]
#   FIVE_THOUSAND_FILE: one side list a line (default: 5,000 generated lines, N 3..6, sides
#   1..12, even totals, python random.Random(5000)).
# Env: REF_HARNESS, REF_SETS (a folder with random200.txt, s8_6_4_10.txt, large20.txt,
#   s100x4.txt), DURATION/REPS for the HTTP part (default 8 / 10).
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/bin}"
five="${2:-}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# No heap trimming and no mmap per large block, as for the reference.
export GLIBC_TUNABLES=glibc.malloc.trim_threshold=1073741824:glibc.malloc.mmap_threshold=33554432

echo "== $(date -u +%H:%M:%S) load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== core (median_us: median over patches of each patch's median)"
"$bin/qp_bench_core" --benchmark_min_time=0.5 \
  --benchmark_filter='BM_quadrangulate(_1thread)?(_repeated)?/(random200|8,6,4,10|large20|100,100,100,100)$|BM_fill_quads_baseline/large20$' \
  2>/dev/null | grep '^BM' | sed 's/  */ /g' | cut -d" " -f1,7-

echo "== 16 sides of 125"
"$bin/qp_decompose_bench" --benchmark_filter=BM_decompose_sixteen 2>/dev/null | grep '^BM'
TIMEFORMAT="whole CLI call: %R s wall, %U s user"
time "$bin/quadpatch" 125 125 125 125 125 125 125 125 125 125 125 125 125 125 125 125 >/dev/null

echo "== 5,000 patches through quadpatch batch"
if [ -z "$five" ]; then
  five="$tmp/five.txt"
  python3 - "$five" <<'EOF'
import random, sys
r = random.Random(5000)
with open(sys.argv[1], "w") as f:
    for _ in range(5000):
        while True:
            s = [r.randint(1, 12) for _ in range(r.randint(3, 6))]
            if sum(s) % 2 == 0:
                break
        f.write(" ".join(map(str, s)) + "\n")
EOF
fi
for threads in 2 1; do
  TIMEFORMAT="batch --threads $threads: %R s wall, %U s user"
  for _ in 1 2 3; do
    time "$bin/quadpatch" batch --threads "$threads" <"$five" >/dev/null
  done
done

if [ -n "${REF_HARNESS:-}" ]; then
  echo "== reference"
  sets="${REF_SETS:-$(dirname "$REF_HARNESS")/..}"
  for f in random200 s8_6_4_10 large20 s100x4; do
    reps=5
    [ "$f" = s8_6_4_10 ] && reps=101
    [ "$f" = s100x4 ] && reps=11
    "$REF_HARNESS" "$sets/$f.txt" "$reps"
    "$REF_HARNESS" --cycle "$sets/$f.txt" "$reps"
  done
  "$REF_HARNESS" --batch "$five"
fi

echo "== HTTP"
DURATION="${DURATION:-8}" REPS="${REPS:-10}" bash bench/http_load.sh "$bin"
echo "== $(date -u +%H:%M:%S) load: $(cut -d' ' -f1-3 /proc/loadavg)"
