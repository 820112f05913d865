#!/bin/sh
# version.sh -- `pvolvis --version` names the release and the build's git
# commit (12 hex digits, "-dirty" when built from a changed tree, or
# "unknown" outside git), and a render's statistics JSON records the same
# release and commit.  Run by tests/run.sh with $PVOLVIS.
PVOLVIS=${PVOLVIS:-build/pvolvis}
case "$PVOLVIS" in /*) ;; *) PVOLVIS=$(pwd)/$PVOLVIS ;; esac
T=$(mktemp -d "${TMPDIR:-/tmp}/pvver.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails+1)); }

v=$("$PVOLVIS" --version) || bad "--version exits 0"
echo "$v"
rel=$(echo "$v" | sed -n 's/^pvolvis \([0-9][0-9.]*\) (commit \([0-9a-f]\{12\}\(-dirty\)\{0,1\}\|unknown\); .*/\1/p')
com=$(echo "$v" | sed -n 's/^pvolvis [0-9.]* (commit \([^;]*\);.*/\1/p')
[ -n "$rel" ] && ok "--version: release $rel, commit $com" || bad "--version: expected 'pvolvis X.Y.Z (commit HEX12|unknown; compiler; flags)', found '$v'"

"$PVOLVIS" render --width 24 --height 24 --out "$T/a.png" --stats "$T/a.json" > /dev/null 2>&1 || bad "render"
grep -q "\"version\": \"$rel\"" "$T/a.json" && ok "stats JSON: version $rel" || bad "stats JSON has no version $rel"
grep -q "\"git_commit\": \"$com\"" "$T/a.json" && ok "stats JSON: git_commit $com" || bad "stats JSON has no git_commit $com"
[ $fails -eq 0 ]
