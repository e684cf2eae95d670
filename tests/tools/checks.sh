# Sourced by the shell tests: each check prints "ok: ..." or "FAIL: ..." and
# counts failures in $fails; `finish NAME` ends the test with its verdict.
fails=0
check() {  # check DESCRIPTION EXPECTED ACTUAL (an exit code, a count, a string)
  if [ "$2" = "$3" ]; then echo "ok: $1"; else echo "FAIL: $1: expected $2, got $3"; fails=$((fails + 1)); fi
}
contains() {  # contains DESCRIPTION FILE PATTERN (grep's basic regular expression)
  if grep -q -- "$3" "$2"; then echo "ok: $1"; else echo "FAIL: $1: '$3' not in:"; cat "$2"; fails=$((fails + 1)); fi
}
col() {  # col FILE NAME: the column NAME of a CSV file's data rows, by its header (quoted fields kept whole)
  awk -v name="$2" '
    function split_csv(line, f,   n, i, c, q, cur) {
      n = 0; cur = ""; q = 0
      for (i = 1; i <= length(line); i++) {
        c = substr(line, i, 1)
        if (q) { if (c == "\"") { if (substr(line, i + 1, 1) == "\"") { cur = cur "\""; i++ } else q = 0 } else cur = cur c }
        else if (c == "\"") q = 1
        else if (c == ",") { f[++n] = cur; cur = "" }
        else cur = cur c
      }
      f[++n] = cur
      return n
    }
    { sub(/\r$/, ""); n = split_csv($0, f) }
    NR == 1 { for (i = 1; i <= n; i++) if (f[i] == name) c = i; if (!c) { print "no column " name > "/dev/stderr"; exit 1 }; next }
    { print f[c] }' "$1"
}
finish() {  # finish NAME
  if [ "$fails" -eq 0 ]; then echo "ok: $1"; else echo "FAIL: $1 ($fails checks failed)"; exit 1; fi
}
