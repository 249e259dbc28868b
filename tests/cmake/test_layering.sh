#!/bin/bash
# The layering check (cmake/check_layers.cmake) can fail: an eddm that links the soft engine,
# or includes one of its headers, stops the configure naming the edge; the clean graph
# configures. Usage: test_layering.sh SOURCE_DIR
set -u
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
run() {  # run VIOLATION EXPECTED_RC PATTERN
  local out rc
  out=$(cmake -S "$src/tests/cmake/layering" -B "$tmp/$1" -DGRANFLOW_SOURCE_DIR="$src" \
    -DVIOLATION="$1" 2>&1)
  rc=$?
  if [[ $2 == 0 && $rc != 0 ]] || [[ $2 != 0 && $rc == 0 ]]; then
    echo "FAIL: violation '$1': configure exit $rc"; echo "$out"; fail=1; return
  fi
  if [[ -n $3 ]] && ! grep -q -- "$3" <<<"$out"; then
    echo "FAIL: violation '$1': no '$3' in"; echo "$out"; fail=1; return
  fi
  echo "ok: violation '$1'"
}
run none 0 ""
run link 1 "granflow_eddm links granflow_engine"
run include 1 "bad.cpp includes"
exit $fail
