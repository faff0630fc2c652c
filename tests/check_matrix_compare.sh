#!/usr/bin/env bash
# The CTest test `determinism_matrix_compare`: tools/determinism-matrix's cross-leg check on fabricated row
# files (no build): all legs with the manifest's rows pass; a golden case missing from one leg, a hash that
# differs from the manifest, an empty leg and a case the manifest lacks each fail, naming the case and leg.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
m="$root/reference/manifest.tsv"
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
mx="$root/tools/determinism-matrix"
fail=0
expect() {  # expect RC PATTERN -- ARGS...: the compare exits RC and its output matches PATTERN
  local rc=$1 pat=$2 out got
  shift 3
  set +e
  out=$("$mx" --compare "$@" 2>&1)
  got=$?
  set -e
  if [ "$got" != "$rc" ] || ! grep -qE -- "$pat" <<< "$out"; then
    echo "FAIL: --compare $* exited $got (want $rc), output should match '$pat':"
    echo "$out"
    fail=1
  fi
}
grep -v '^#' "$m" > "$t/a.tsv"
cases=$(wc -l < "$t/a.tsv")
first=$(head -n 1 "$t/a.tsv" | cut -f1)
hash=$(head -n 1 "$t/a.tsv" | cut -f5)
expect 0 "^$first +${hash:0:16} +2/2 legs same$" -- x="$t/a.tsv" y="$t/a.tsv"
grep -v "^texture/synth_procedural_256_left	" "$t/a.tsv" > "$t/missing.tsv"
expect 1 "^texture/synth_procedural_256_left .* 1/2 legs MISSING in y" -- x="$t/a.tsv" y="$t/missing.tsv"
sed "1s/$hash/$(printf '0%.0s' {1..64})/" "$t/a.tsv" > "$t/differ.tsv"
expect 1 "^$first .* 2/2 legs DIFFER in y$" -- x="$t/a.tsv" y="$t/differ.tsv"
: > "$t/empty.tsv"
expect 1 "0/1 legs MISSING in e" -- e="$t/empty.tsv"
[ "$("$mx" --compare e="$t/empty.tsv" | grep -c 'MISSING in e')" = "$cases" ] || { echo "FAIL: not every case MISSING"; fail=1; }
{ cat "$t/a.tsv"; printf 'stray/case\t1\t1\t1\tabcd\tcmd\n'; } > "$t/extra.tsv"
expect 1 "^stray/case +\(no manifest row\) 1/1 legs DIFFER in x" -- x="$t/extra.tsv"
expect 1 "no rows file" -- x="$t/nothing.tsv"
[ $fail = 0 ] && echo "determinism-matrix --compare: $cases golden cases; missing, differing, empty and stray legs fail"
exit $fail
