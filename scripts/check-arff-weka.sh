#!/usr/bin/env bash
# Checks that Touchline's ARFF data sets load in Weka 3.6 (Debian's `weka` package).
#
#   scripts/check-arff-weka.sh [FILE.arff ...]
#
# With no file, records two synthetic sessions in a temp data directory with the `touchline`
# binary (TOUCHLINE_BIN, default: `cargo run -q -p touchline --`) and checks the data sets
# `touchline dataset build` makes from them, with and without --with-memory.
# Weka's `weka.core.Instances` exits 0 even when it rejects a file, so this script reads its
# output: it must print `Num Instances:` and no exception. Installs weka when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

jar=/usr/share/java/weka.jar
if [ ! -f "$jar" ]; then
  echo "== installing weka (Debian package)"
  if ! apt-get install -y weka >/dev/null 2>&1; then
    apt-get update >/dev/null
    apt-get install -y weka >/dev/null
  fi
fi

files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  read -r -a touchline <<<"${TOUCHLINE_BIN:-cargo run -q -p touchline --}"
  "${touchline[@]}" sessions --data-dir "$tmp/data" record-synthetic --cycles 600 --seed 1 --tag weka >/dev/null
  "${touchline[@]}" sessions --data-dir "$tmp/data" record-synthetic --cycles 600 --seed 2 --tag weka >/dev/null
  "${touchline[@]}" dataset --data-dir "$tmp/data" build --tag weka --out "$tmp/table2.arff" --format arff
  "${touchline[@]}" dataset --data-dir "$tmp/data" build --tag weka --with-memory --out "$tmp/memory.arff" --format arff
  files=("$tmp/table2.arff" "$tmp/memory.arff")
fi

status=0
for f in "${files[@]}"; do
  out=$(java -cp "$jar" weka.core.Instances "$f" 2>&1 || true)
  expected=$(sed -n '/^@data/,$p' "$f" | tail -n +2 | grep -cv '^\s*$' || true)
  got=$(printf '%s\n' "$out" | sed -n 's/^Num Instances:[[:space:]]*//p')
  if printf '%s\n' "$out" | grep -q 'Exception'; then
    echo "FAIL $f: weka rejected it:"; printf '%s\n' "$out" | head -5; status=1
  elif [ "$got" != "$expected" ]; then
    echo "FAIL $f: weka read '${got:-nothing}' instances, the file has $expected"; status=1
  else
    attrs=$(printf '%s\n' "$out" | sed -n 's/^Num Attributes:[[:space:]]*//p')
    echo "ok   $f: weka 3.6 loads $got instances, $attrs attributes"
  fi
done
exit $status
