#!/usr/bin/env bash
# Regenerates the learner's golden files from Weka 3.6.14's PART.
#
# For every line `<name> <arff> [options]` of services/learner/tests/data/golden/manifest.txt it
# runs `java -cp weka.jar weka.classifiers.rules.PART -t <arff> [options] -x 10 -s 1` and writes
#   <name>.rules.txt    the model text exactly as PART.toString() prints it
#   <name>.summary.txt  rule count, build time, training accuracy, 10-fold CV (seed 1) figures
# Existing files are kept unless --force is given (the robosoccer summaries came from a slower
# reference run and include timings worth keeping). --only REGEX restricts to matching names.
#
# Needs: `apt-get install -y weka` (jar at /usr/share/java/weka.jar, override with WEKA_JAR).
set -euo pipefail
cd "$(dirname "$0")/.."

WEKA_JAR=${WEKA_JAR:-/usr/share/java/weka.jar}
GOLDEN=services/learner/tests/data/golden
ARFF_DIR=services/learner/tests/data/arff
force=0
only='.'
while [[ $# -gt 0 ]]; do
  case "$1" in
    --force) force=1 ;;
    --only) only="$2"; shift ;;
    *) echo "usage: $0 [--force] [--only REGEX]" >&2; exit 2 ;;
  esac
  shift
done
[[ -f "$WEKA_JAR" ]] || { echo "no Weka jar at $WEKA_JAR (apt-get install -y weka)" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

grep -v '^#' "$GOLDEN/manifest.txt" | while read -r name arff opts; do
  [[ -z "$name" ]] && continue
  [[ "$name" =~ $only ]] || continue
  if [[ $force == 0 && -f "$GOLDEN/$name.rules.txt" && -f "$GOLDEN/$name.summary.txt" ]]; then
    continue
  fi
  echo "== $name: PART $opts on $arff" >&2
  # shellcheck disable=SC2086
  java -Xmx2g -cp "$WEKA_JAR" weka.classifiers.rules.PART -t "$ARFF_DIR/$arff" $opts \
    -x 10 -s 1 >"$tmp/out.txt"
  # The model text: from the "PART decision list" header to the "Number of Rules" line.
  awk '/^PART decision list$/ {on=1} on {print} /^Number of Rules/ {exit}' "$tmp/out.txt" \
    >"$GOLDEN/$name.rules.txt"
  awk -v name="$name" -v opts="$opts" -v arff="$arff" '
    function pct(c, t) { return sprintf("%.4f", 100 * c / t) }
    /^Number of Rules/ { rules = $NF }
    /^Time taken to build model/ { secs = $(NF-1) }
    /=== Error on training data ===/ { sect = "train" }
    /=== Stratified cross-validation ===/ { sect = "cv" }
    /^Correctly Classified Instances/ { correct[sect] = $4 }
    /^Incorrectly Classified Instances/ { wrong[sect] = $4 }
    /^Kappa statistic/ { kappa[sect] = $3 }
    sect == "cv" && /^ *[0-9.]+( +[0-9.]+)* \| +[a-z]+ = / {
      row = $0; sub(/ *\|.*/, "", row); gsub(/^ +/, "", row); gsub(/ +/, ",", row)
      conf = conf "cv_confusion_row=" row "\n"
    }
    END {
      printf "weka_version=3.6.14\npart_options=%s\ntrain_file=%s\nrules=%s\nseconds=%s\n", opts, arff, rules, secs
      printf "train_accuracy=%s\n", pct(correct["train"], correct["train"] + wrong["train"])
      printf "cv_folds=10\ncv_seed=1\ncv_accuracy=%s\ncv_correct=%s\ncv_kappa=%s\n", pct(correct["cv"], correct["cv"] + wrong["cv"]), correct["cv"], kappa["cv"]
      printf "%s", conf
    }' "$tmp/out.txt" >"$GOLDEN/$name.summary.txt"
done
