#!/usr/bin/env bash
# Runs Weka 3.6.14's PART and Touchline's on the robosoccer sets at the paper's sizes (5,370 /
# 16,124 / 24,594 instances) and prints rule counts, 10-fold CV accuracy (seed 1) and training
# and CV times side by side, with the speed-up ratios, and whether the rule lists are identical.
#
# Usage: scripts/compare-weka.sh [--no-cv] [--sizes "5370 16124 24594"] [PART options, e.g. -M 10]
# train_cpu columns are the CPU time of the build on each side (less sensitive to a loaded
# machine than wall time): Weka's building thread, Touchline's whole process (its build splits
# large nodes over a pool of all cores; TL_THREADS=1 runs it on one). --no-cv times training
# only.
# Needs `apt-get install -y weka` (WEKA_JAR overrides /usr/share/java/weka.jar) and a JDK >= 11
# (single-file source launch). Times are wall clock inside one process each: Weka's build and
# crossValidateModel in one JVM (the CV runs warm), Touchline's `learn` and `cross_validate`
# (build and CV folds on a pool of all cores, or TL_THREADS) with ARFF parsing excluded on both
# sides.
set -euo pipefail
cd "$(dirname "$0")/.."

WEKA_JAR=${WEKA_JAR:-/usr/share/java/weka.jar}
DATA=services/learner/tests/data/arff
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
[[ -f "$WEKA_JAR" ]] || { echo "no Weka jar at $WEKA_JAR (apt-get install -y weka)" >&2; exit 1; }

cargo build --release -q -p touchline-learner --example part_timing
TL="$CARGO_TARGET_DIR/release/examples/part_timing"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

nocv=0
sizes="5370 16124 24594"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-cv) nocv=1; shift ;;
    --sizes) sizes="$2"; shift 2 ;;
    *) break ;;
  esac
done
java_opts=()
tl_opts=()
if [[ $nocv == 1 ]]; then java_opts=(-Dnocv=true); tl_opts=(--no-cv); fi

field() { sed -n "s/^$1=//p" "$2"; }
model() { sed -n '/^PART decision list$/,$p' "$1"; }

ratio() { awk -v a="$1" -v b="$2" 'BEGIN{ if (a == "" || b == "" || b == 0) print "-"; else printf "%.1fx", a/b }'; }
fmt='%-17s %6s %6s %8s %8s %9s %8s %7s %9s %8s %7s %9s %8s %7s %s\n'
# shellcheck disable=SC2059
printf "$fmt" data weka_r tl_r weka_cv% tl_cv% weka_tr_s tl_tr_s tr_x weka_cpu tl_cpu cpu_x \
  weka_cv_s tl_cv_s cv_x rules
for n in $sizes; do
  f="$DATA/robosoccer_$n.arff"
  java -Xmx2g "${java_opts[@]}" -cp "$WEKA_JAR" scripts/weka/WekaPartTiming.java "$f" "$@" \
    >"$tmp/weka.txt"
  "$TL" "$f" "${tl_opts[@]}" ${TL_THREADS:+--threads "$TL_THREADS"} "$@" >"$tmp/tl.txt"
  same=differ
  cmp -s <(model "$tmp/weka.txt") <(model "$tmp/tl.txt") && same=identical
  wt=$(field train_seconds "$tmp/weka.txt"); tt=$(field train_seconds "$tmp/tl.txt")
  wu=$(field train_cpu_seconds "$tmp/weka.txt"); tu=$(field train_cpu_seconds "$tmp/tl.txt")
  wc=$(field cv_seconds "$tmp/weka.txt"); tc=$(field cv_seconds "$tmp/tl.txt")
  # shellcheck disable=SC2059
  printf "$fmt" "robosoccer_$n" \
    "$(field rules "$tmp/weka.txt")" "$(field rules "$tmp/tl.txt")" \
    "$(field cv_accuracy "$tmp/weka.txt")" "$(field cv_accuracy "$tmp/tl.txt")" \
    "$wt" "$tt" "$(ratio "$wt" "$tt")" "$wu" "$tu" "$(ratio "$wu" "$tu")" \
    "${wc:--}" "${tc:--}" "$(ratio "$wc" "$tc")" "$same"
done
uptime | sed 's/^/# machine: /'
