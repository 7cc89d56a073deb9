#!/usr/bin/env bash
# Regenerates the learner's golden files from Weka 3.6.14's PART.
#
# For every line `<name> <arff> [options]` of services/learner/tests/data/golden/manifest.txt it
# runs `java -cp weka.jar weka.classifiers.rules.PART -t <arff> [options] -x 10 -s 1` and writes
#   <name>.rules.txt    the model text exactly as PART.toString() prints it
#   <name>.summary.txt  rule count, build time, training accuracy, 10-fold CV (seed 1) figures
# Existing files are kept unless --force is given (the robosoccer summaries came from a slower
# reference run and include timings worth keeping). --only REGEX restricts to matching names.
# --check writes nothing: it reruns Weka for every (matching) case and reports, per case,
# whether the committed rules file is byte-identical to Weka's and whether the committed
# summary has Weka's rule count, training accuracy and CV accuracy; it exits 1 on any difference.
#
# Needs: `apt-get install -y weka` (jar at /usr/share/java/weka.jar, override with WEKA_JAR).
set -euo pipefail
cd "$(dirname "$0")/.."

WEKA_JAR=${WEKA_JAR:-/usr/share/java/weka.jar}
GOLDEN=services/learner/tests/data/golden
ARFF_DIR=services/learner/tests/data/arff
force=0
check=0
only='.'
while [[ $# -gt 0 ]]; do
  case "$1" in
    --force) force=1 ;;
    --check) check=1 ;;
    --only) only="$2"; shift ;;
    *) echo "usage: $0 [--force | --check] [--only REGEX]" >&2; exit 2 ;;
  esac
  shift
done
[[ -f "$WEKA_JAR" ]] || { echo "no Weka jar at $WEKA_JAR (apt-get install -y weka)" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out_dir=$GOLDEN
if [[ $check == 1 ]]; then
  out_dir=$tmp/golden
  mkdir -p "$out_dir"
  : >"$tmp/failed"
fi

grep -v '^#' "$GOLDEN/manifest.txt" | while read -r name arff opts; do
  [[ -z "$name" ]] && continue
  [[ "$name" =~ $only ]] || continue
  if [[ $check == 0 && $force == 0 && -f "$GOLDEN/$name.rules.txt" && -f "$GOLDEN/$name.summary.txt" ]]; then
    continue
  fi
  echo "== $name: PART $opts on $arff" >&2
  # shellcheck disable=SC2086
  java -Xmx2g -cp "$WEKA_JAR" weka.classifiers.rules.PART -t "$ARFF_DIR/$arff" $opts \
    -x 10 -s 1 >"$tmp/out.txt"
  # The model text: from the "PART decision list" header to the "Number of Rules" line.
  awk '/^PART decision list$/ {on=1} on {print} /^Number of Rules/ {exit}' "$tmp/out.txt" \
    >"$out_dir/$name.rules.txt"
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
    }' "$tmp/out.txt" >"$out_dir/$name.summary.txt"
  if [[ $check == 1 ]]; then
    rules_ok=differ summary_ok=differ
    cmp -s "$out_dir/$name.rules.txt" "$GOLDEN/$name.rules.txt" && rules_ok=identical
    # Some committed summaries came from another reference run with more fields; compare the
    # figures both kinds have.
    key_fields() { grep -E '^(rules|train_accuracy|cv_accuracy)=' "$1" 2>/dev/null; }
    cmp -s <(key_fields "$out_dir/$name.summary.txt") <(key_fields "$GOLDEN/$name.summary.txt") \
      && summary_ok=identical
    printf '%-28s rules %-9s summary %s\n' "$name" "$rules_ok" "$summary_ok"
    [[ $rules_ok == identical && $summary_ok == identical ]] || echo "$name" >>"$tmp/failed"
  fi
done
if [[ $check == 1 ]]; then
  if [[ -s "$tmp/failed" ]]; then
    echo "$(wc -l <"$tmp/failed") case(s) differ from Weka" >&2
    exit 1
  fi
  echo "all checked cases equal Weka's output" >&2
fi
