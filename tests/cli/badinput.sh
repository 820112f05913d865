#!/bin/sh
# badinput.sh -- every kind of bad input to build/pvolvis, table-driven: each
# row is a command, the exit status it must give (README, "Exit statuses"),
# a piece of the one error line it must print, and what it needs (most rows
# nothing).  For every row: the status is the one expected, stderr holds
# exactly one line that is not a warning, that line starts "pvolvis: " and
# contains the piece, and the output folder ($O, where every row's outputs
# go) is empty afterwards: no final file and no temporary.  Then a render
# interrupted by SIGTERM must leave neither its PNG nor a temporary.
# Run by tests/run.sh with $PVOLVIS (the binary); exits non-zero naming
# every failed row.  Rows needing mount (a read-only bind, a tiny tmpfs),
# another user (setpriv, for "permission denied" as root) or a machine
# with less memory than a row asks for are skipped, and say so, where the
# machine cannot.
PVOLVIS=${PVOLVIS:-build/pvolvis}
case "$PVOLVIS" in /*) ;; *) PVOLVIS=$(pwd)/$PVOLVIS ;; esac
P=$PVOLVIS
T=$(mktemp -d "${TMPDIR:-/tmp}/pvbad.XXXXXX") || exit 1
MOUNTS=""
cleanup() {
  for m in $MOUNTS; do umount "$m" 2>/dev/null; done
  chmod -R u+w "$T" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
fails=0; failed=""; passed=0; skipped=0
O=$T/out
mkdir -p "$O"

# ------------------------------------------------------------ fixtures
G=$T/fin.xyz Q=$T/fin.q
"$P" gen bluntfin --dims 6x5x4 --out "$T/fin" > /dev/null || { echo "FAIL: gen fixtures"; exit 1; }
"$P" gen bluntfin --dims 6x5x5 --out "$T/fin2" > /dev/null || exit 1
"$P" gen bluntfin --dims 6x5x4 --fortran --out "$T/ff" > /dev/null || exit 1
FG=$T/ff.xyz FQ=$T/ff.q
size() { wc -c < "$1" | tr -d ' '; }
# put(FILE, OFFSET, OCTAL-ESCAPES): overwrite bytes in place
put() { printf "$3" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none; }
# a header (octal escapes) followed by the good grid's data
hdr() { printf "$2" > "$1"; tail -c +13 "$G" >> "$1"; }

: > "$T/empty"
head -c 8 "$G" > "$T/h8.xyz"
head -c 100 "$G" > "$T/t100.xyz"
head -c $(( $(size "$G") - 1 )) "$G" > "$T/short1.xyz"
head -c 100 "$Q" > "$T/t100.q"
head -c $(( $(size "$FG") - 4 )) "$FG" > "$T/fshort.xyz"
cp "$G" "$T/pad.xyz"; printf 'garbage!' >> "$T/pad.xyz"
hdr "$T/zero.xyz" '\000\000\000\000\000\000\000\005\000\000\000\004'
hdr "$T/neg.xyz" '\377\377\377\377\000\000\000\005\000\000\000\004'
hdr "$T/huge.xyz" '\000\020\000\000\000\020\000\000\000\020\000\000'
# 1024^3 points, float64 + IBLANK, as a sparse file: a valid header and
# size, far more memory than any machine here
printf '\000\000\004\000\000\000\004\000\000\000\004\000' > "$T/sparse.xyz"
truncate -s 30064771084 "$T/sparse.xyz" 2> /dev/null || rm -f "$T/sparse.xyz"
# multi-grid: two blocks, counts that lie
MG=tests/fuzz/corpus_plot3d
cp "$MG/plain_be_f32_multi.xyz" "$T/mb.xyz"; cp "$MG/plain_be_f32_multi.q" "$T/mb.q"
cp "$T/mb.xyz" "$T/liehi.xyz"; put "$T/liehi.xyz" 0 '\000\000\000\003'
cp "$T/mb.xyz" "$T/lielo.xyz"; put "$T/lielo.xyz" 0 '\000\000\000\001'
cp "$MG/fortran_be_f32_multi.xyz" "$T/flie.xyz"; put "$T/flie.xyz" 4 '\000\000\000\003'
# Fortran record markers that disagree with the sizes
cp "$FG" "$T/fend.xyz"; put "$T/fend.xyz" $(( $(size "$FG") - 4 )) '\000\000\000\001'
cp "$FG" "$T/fstart.xyz"; put "$T/fstart.xyz" 20 '\000\000\000\001'
cp "$FQ" "$T/fq.q"; put "$T/fq.q" 20 '\000\000\000\030'
# non-finite values (big-endian float32): NaN in x of a point, +inf in rho
cp "$G" "$T/nan.xyz"; put "$T/nan.xyz" 20 '\177\300\000\000'
cp "$Q" "$T/inf.q"; put "$T/inf.q" 40 '\177\200\000\000'
printf 'this is a text file, not a grid\n' > "$T/text.xyz"
"$P" render --width 8 --height 8 --out "$T/pic.png" > /dev/null 2>&1 || { echo "FAIL: render fixture"; exit 1; }
mkdir -p "$T/adir"
touch "$T/afile"

# configs: cfg NAME 'printf text'
cfg() { printf "$2" > "$T/$1.ini"; }
cfg badsec '[bogus]\nx = 1\n'
cfg badkey '[view]\nbogus = 1\n'
cfg nosec 'width = 4\n[view]\n'
cfg int '[view]\nwidth = abc\n'
cfg num '[view]\nfov = wide\n'
cfg range '[view]\nwidth = 0\n'
cfg fovr '[view]\nfov = 180\n'
cfg vec '[view]\neye = 1 2\ncenter = 0 0 0\n'
cfg choice '[grid]\nfallback = maybe\n'
cfg planes '[grid]\nplanes = compact\n'
cfg func '[grid]\nfunction = vorticity\n'
cfg dims '[grid]\ndims = 4x4\n'
cfg dimsbig '[grid]\ndims = 4096x4096x4096\n'
cfg dimsmem '[grid]\ndims = 1000x1000x1000\n'
cfg twice '[view]\nwidth = 8\nwidth = 9\n'
cfg cont '[view]\nwidth = 8\n  9\n'
cfg malformed '[view]\nthis line has no equals sign\n'
cfg long "[transfer]\ncolour = $(i=0; while [ $i -lt 60 ]; do printf '%d 0 0 0, ' $i; i=$((i+1)); done)60 0 0 0\n"
printf '[view]\nwidth = 8\0\n' > "$T/nul.ini"
cfg eyeonly '[view]\neye = 1 2 3\n'
cfg uponly '[view]\nup = 0 1 0\n'
cfg same '[view]\neye = 1 1 1\ncenter = 1 1 1\n'
cfg parallel '[view]\neye = 0 0 10\ncenter = 0 0 0\nup = 0 0 1\n'
cfg blind '[view]\neye = 100 100 100\ncenter = 200 200 200\nwidth = 16\nheight = 16\n'
cfg behind '[view]\neye = -50 -50 -50\ncenter = -60 -60 -60\nwidth = 16\nheight = 16\n'
cfg opempty '[transfer]\nopacity =\n'
cfg colempty '[transfer]\ncolour =\n'
cfg inverted '[transfer]\nopacity = 1 0.1, 0 0.2\n'
cfg colinv '[transfer]\ncolour = 1 0 0 0, 0.5 1 1 1\n'
cfg colrange '[transfer]\ncolour = 0 2 0 0\n'
cfg opaque '[transfer]\nopacity = 0 1\n'
cfg opzero '[transfer]\nopacity = 0 0, 1 0\n'
cfg opoutside '[transfer]\nopacity = 0 0, 100 0, 101 0.5\n'
cfg oppoint '[transfer]\nopacity = 0 0.1 0.2\n'
cfg xyzonly "[grid]\nxyz = $G\n"
cfg procs '[sweep]\nprocs = 4-2\n'
cfg missingdata '[grid]\nxyz = nothere.xyz\nq = nothere.q\n'
cfg badblock "[grid]\nxyz = $T/fin.xyz\nq = $T/fin.q\nblock = 1\n"
cfg nan "[grid]\nxyz = $T/nan.xyz\nq = $T/fin.q\n"
cfg gamma '[grid]\ngamma = 1e999\n'
cfg filesempty "[grid]\nfiles = \$T/fin.xyz + \$T/fin.q, , x.vts\n"
cfg filesboth "[grid]\nfiles = \$T/a.vts\nfile = \$T/b.vts\n"

# files other tools write (tests/extwrite: stdio and libcgns): a cut
# ASCII grid, a 2-D one, an unstructured CGNS zone, .p3d meta files
EXT=${BUILD:-build}/tests/extwrite
case "$EXT" in /*) ;; *) EXT=$(pwd)/$EXT ;; esac
HAVE_EXT=0
mkdir -p "$T/ext"
[ -x "$EXT" ] && (cd "$T/ext" && "$EXT") && HAVE_EXT=1
X=$T/ext
printf '1\n2 2 2\n0 1 0 1 0 1 0 1\n0 0 1 1 0 0 1 1 0 0 0 zero 1 1 1 1\n' > "$T/word.xyz"
printf '{ "filenames": [ { "xyz": "a.xyz", "q": "a.q" }, ] ' > "$T/cut.p3d"
printf '{ "filenames": [ { "xyz": "a.xyz", "q": "a.q" } ], "colour": 1 }' > "$T/key.p3d"

# what the machine allows
HAVE_MOUNT=0
mkdir -p "$T/ro" "$T/tiny"
if mount --bind "$T/ro" "$T/ro" 2> /dev/null; then
  MOUNTS="$T/ro $MOUNTS"
  if mount -o remount,bind,ro "$T/ro" 2> /dev/null && ! touch "$T/ro/x" 2> /dev/null; then
    if mount -t tmpfs -o size=16k tmpfs "$T/tiny" 2> /dev/null; then MOUNTS="$T/tiny $MOUNTS"; HAVE_MOUNT=1; fi
  fi
fi
# another user, for permission denied (root reads and writes anything)
NOBODY=""
if [ "$(id -u)" -eq 0 ]; then
  command -v setpriv > /dev/null 2>&1 && setpriv --reuid=65534 --regid=65534 --clear-groups true 2> /dev/null &&
    NOBODY="setpriv --reuid=65534 --regid=65534 --clear-groups"
else
  NOBODY=" "
fi
mkdir -p "$T/locked"; chmod 755 "$T/locked"   # writable by its owner only
cp "$G" "$T/secret.xyz"; chmod 600 "$T/secret.xyz"
chmod 755 "$T"
# memory of this machine, GiB (rows asking for more than it has are skipped
# where it has that much)
MEMG=$(awk '/MemTotal/ { printf "%d", $2 / 1048576 }' /proc/meminfo 2> /dev/null)
MEMG=${MEMG:-0}

# ------------------------------------------------------------ the table
# name | status | piece of the message | needs | command
# needs: -  mount  nobody  mem<N (machine under N GiB)  sparse
R="render --width 16 --height 16 --out $O/o.png --stats $O/s.json"
while IFS='|' read -r name want piece needs cmd; do
  case "$name" in ''|'#'*) continue ;; esac
  name=$(echo "$name" | tr -d ' '); want=$(echo "$want" | tr -d ' '); needs=$(echo "$needs" | tr -d ' ')
  piece=$(echo "$piece" | sed 's/^ *//; s/ *$//')
  skip=""
  case "$needs" in
    mount) [ "$HAVE_MOUNT" -eq 1 ] || skip="mount not allowed here" ;;
    nobody) [ -n "$NOBODY" ] || skip="no other user (setpriv) here" ;;
    mem\<*) lim=${needs#mem<}; [ "$MEMG" -lt "$lim" ] || skip="machine has ${MEMG} GiB" ;;
    sparse) [ -f "$T/sparse.xyz" ] && [ "$MEMG" -lt 100 ] || skip="no sparse file or too much memory" ;;
    ext) [ "$HAVE_EXT" -eq 1 ] || skip="tests/extwrite not built ($EXT)" ;;
  esac
  if [ -n "$skip" ]; then echo "skip $name: $skip"; skipped=$((skipped + 1)); continue; fi
  eval "$cmd" > "$T/stdout" 2> "$T/stderr" < /dev/null
  got=$?
  bad=""
  [ "$got" = "$want" ] || bad="exit status $got, expected $want"
  errs=$(grep -v '^pvolvis: warning: ' "$T/stderr")
  nerr=$(printf '%s' "$errs" | grep -c '')
  if [ -z "$bad" ] && [ "$want" != 0 ]; then
    if [ "$nerr" -ne 1 ]; then bad="$nerr error lines, expected one"
    else
      case "$errs" in "pvolvis: "*) ;; *) bad="message does not start 'pvolvis: '" ;; esac
      case "$errs" in *"$piece"*) ;; *) bad="${bad:+$bad; }message lacks '$piece'" ;; esac
    fi
  fi
  left=$(ls -A "$O" "$T/ro" "$T/tiny" "$T/locked" 2> /dev/null | grep -v ':$' | grep -v '^$')
  [ -z "$left" ] || bad="${bad:+$bad; }left behind: $(echo $left)"
  rm -rf "$O"/* "$O"/.[!.]* 2> /dev/null; rm -rf "$T/tiny"/* "$T/locked"/* 2> /dev/null
  if [ -n "$bad" ]; then
    echo "FAIL $name: $bad"; echo "     command: $cmd"; sed 's/^/     stderr: /' "$T/stderr"
    fails=$((fails + 1)); failed="$failed $name"
  else
    echo "ok   $name ($got): $(echo "$errs" | cut -c 1-150)"; passed=$((passed + 1))
  fi
done <<EOF
# --- PLOT3D files
p3-empty        | 4 | file is empty                        | -      | "\$P" $R --xyz "\$T/empty" --q "\$Q"
p3-empty-q      | 4 | file is empty                        | -      | "\$P" $R --xyz "\$G" --q "\$T/empty"
p3-header-short | 4 | expected at least 12                 | -      | "\$P" $R --xyz "\$T/h8.xyz" --q "\$Q"
p3-trunc-data   | 4 | file is 100 bytes, expected at least | -      | "\$P" $R --xyz "\$T/t100.xyz" --q "\$Q"
p3-trunc-1byte  | 4 | expected at least 1452               | -      | "\$P" $R --xyz "\$T/short1.xyz" --q "\$Q"
p3-trunc-q      | 4 | expected at least 2428               | -      | "\$P" $R --xyz "\$G" --q "\$T/t100.q"
p3-trunc-fortran| 4 | expected 1468                        | -      | "\$P" $R --xyz "\$T/fshort.xyz" --q "\$FQ"
p3-garbage-tail | 4 | fits no layout                       | -      | "\$P" $R --xyz "\$T/pad.xyz" --q "\$Q"
p3-dims-zero    | 4 | dimensions 0 x 5 x 4                 | -      | "\$P" $R --xyz "\$T/zero.xyz" --q "\$Q"
p3-dims-neg     | 4 | dimensions -1 x 5 x 4                | -      | "\$P" $R --xyz "\$T/neg.xyz" --q "\$Q"
p3-dims-overflow| 4 | points allowed                       | -      | "\$P" $R --xyz "\$T/huge.xyz" --q "\$Q"
p3-dims-memory  | 7 | more than the machine's              | sparse | "\$P" $R --xyz "\$T/sparse.xyz" --q "\$Q"
p3-dims-differ  | 4 | expected the same dimensions         | -      | "\$P" $R --xyz "\$G" --q "\$T/fin2.q"
p3-count-high   | 4 | does the block count lie             | -      | "\$P" $R --xyz "\$T/liehi.xyz" --q "\$T/mb.q"
p3-count-low    | 4 | does the block count lie             | -      | "\$P" $R --xyz "\$T/lielo.xyz" --q "\$T/mb.q"
p3-count-fortran| 4 | does the block count lie             | -      | "\$P" $R --xyz "\$T/flie.xyz" --q "\$Q"
p3-marker-end   | 4 | record marker at byte 1464 is 1      | -      | "\$P" $R --xyz "\$T/fend.xyz" --q "\$FQ"
p3-marker-start | 4 | record marker at byte 20 is 1        | -      | "\$P" $R --xyz "\$T/fstart.xyz" --q "\$FQ"
p3-marker-q     | 4 | record marker at byte 20 is 24       | -      | "\$P" $R --xyz "\$FG" --q "\$T/fq.q"
p3-nan          | 4 | coordinates are not finite           | -      | "\$P" $R --xyz "\$T/nan.xyz" --q "\$Q"
p3-inf          | 4 | values are not finite                | -      | "\$P" $R --xyz "\$G" --q "\$T/inf.q"
p3-nan-field    | 4 | coordinates are not finite           | -      | "\$P" field --xyz "\$T/nan.xyz" --q "\$Q" --out "\$O/f.raw"
p3-inf-field    | 4 | values are not finite                | -      | "\$P" field --q "\$T/inf.q" --out "\$O/f.raw"
p3-text         | 4 | text                                 | -      | "\$P" $R --xyz "\$T/text.xyz" --q "\$Q"
p3-png          | 4 | a PNG image signature                | -      | "\$P" $R --xyz "\$T/pic.png" --q "\$Q"
p3-q-as-grid    | 4 | was a q file given as the grid       | -      | "\$P" $R --xyz "\$Q" --q "\$Q"
p3-grid-as-q    | 4 | was an xyz file given as the solution| -      | "\$P" $R --xyz "\$G" --q "\$G"
p3-missing      | 3 | No such file or directory            | -      | "\$P" $R --xyz "\$T/none.xyz" --q "\$Q"
p3-folder       | 3 | not a regular file                   | -      | "\$P" $R --xyz "\$T/adir" --q "\$Q"
p3-empty-name   | 2 | '--xyz' needs a value (PLOT3D grid file), found an empty string | -      | "\$P" $R --xyz '' --q "\$Q"
p3-unreadable   | 3 | Permission denied                    | nobody | \$NOBODY "\$P" render --width 16 --height 16 --out /dev/null --xyz "\$T/secret.xyz" --q "\$Q"
p3-block        | 2 | block 1 requested                    | -      | "\$P" $R --xyz "\$G" --q "\$Q" --block 1
p3-block-config | 2 | [grid] block in                      | -      | "\$P" $R --config "\$T/badblock.ini"
p3-field-differ | 4 | expected the same dimensions         | -      | "\$P" field --xyz "\$G" --q "\$T/fin2.q" --out "\$O/f.raw"
p3-field-trunc  | 4 | expected at least                    | -      | "\$P" field --q "\$T/t100.q" --out "\$O/f.raw"
# --- configs
cf-section      | 5 | unknown section [bogus]              | -      | "\$P" $R --config "\$T/badsec.ini"
cf-key          | 5 | unknown key 'bogus'                  | -      | "\$P" $R --config "\$T/badkey.ini"
cf-no-section   | 5 | outside any section                  | -      | "\$P" $R --config "\$T/nosec.ini"
cf-int          | 5 | width: expected an integer, found 'abc' | -   | "\$P" $R --config "\$T/int.ini"
cf-number       | 5 | fov: expected a number, found 'wide' | -      | "\$P" $R --config "\$T/num.ini"
cf-range        | 5 | width: 0 out of range                | -      | "\$P" $R --config "\$T/range.ini"
cf-range-fov    | 5 | fov: 180 out of range                | -      | "\$P" $R --config "\$T/fovr.ini"
cf-huge-number  | 5 | gamma: expected a number             | -      | "\$P" $R --config "\$T/gamma.ini"
cf-vec3         | 5 | expected three numbers               | -      | "\$P" $R --config "\$T/vec.ini"
cf-choice       | 5 | fallback: expected one of            | -      | "\$P" $R --config "\$T/choice.ini"
cf-planes       | 5 | planes: expected one of              | -      | "\$P" $R --config "\$T/planes.ini"
cf-function     | 5 | unknown function 'vorticity'         | -      | "\$P" $R --config "\$T/func.ini"
cf-dims         | 5 | expected NIxNJxNK                    | -      | "\$P" $R --config "\$T/dims.ini"
cf-dims-points  | 5 | makes 68719476736 points             | -      | "\$P" $R --config "\$T/dimsbig.ini"
cf-dims-memory  | 7 | more than the machine's              | mem<90 | "\$P" $R --config "\$T/dimsmem.ini"
cf-twice        | 5 | given twice (first on line 2)        | -      | "\$P" $R --config "\$T/twice.ini"
cf-continued    | 5 | an indented line continues           | -      | "\$P" $R --config "\$T/cont.ini"
cf-malformed    | 5 | :2: malformed line                   | -      | "\$P" $R --config "\$T/malformed.ini"
cf-long-line    | 5 | :2: line longer than                 | -      | "\$P" $R --config "\$T/long.ini"
cf-nul          | 5 | NUL byte                             | -      | "\$P" $R --config "\$T/nul.ini"
cf-missing      | 3 | cannot read config                   | -      | "\$P" $R --config "\$T/none.ini"
cf-folder       | 3 | is a folder                          | -      | "\$P" $R --config "\$T/adir"
cf-empty-name   | 2 | '--config' needs a value (INI file (configs/*.ini)), found an empty string | -      | "\$P" $R --config ''
cf-eye-alone    | 5 | gives eye without center             | -      | "\$P" $R --config "\$T/eyeonly.ini"
cf-up-alone     | 5 | gives up without eye and center      | -      | "\$P" $R --config "\$T/uponly.ini"
cf-eye-center   | 5 | eye and center are the same point    | -      | "\$P" $R --config "\$T/same.ini"
cf-up-parallel  | 5 | parallel to the view direction       | -      | "\$P" $R --config "\$T/parallel.ini"
cf-sees-nothing | 5 | view sees no part of the grid        | -      | "\$P" $R --config "\$T/blind.ini"
cf-looks-away   | 5 | view sees no part of the grid        | -      | "\$P" $R --config "\$T/behind.ini"
cf-tf-empty     | 5 | opacity is empty                     | -      | "\$P" $R --config "\$T/opempty.ini"
cf-tf-col-empty | 5 | colour is empty                      | -      | "\$P" $R --config "\$T/colempty.ini"
cf-tf-inverted  | 5 | expected increasing values           | -      | "\$P" $R --config "\$T/inverted.ini"
cf-tf-col-inv   | 5 | expected increasing values           | -      | "\$P" $R --config "\$T/colinv.ini"
cf-tf-col-range | 5 | outside [0, 1]                       | -      | "\$P" $R --config "\$T/colrange.ini"
cf-tf-opaque    | 5 | opaque wall                          | -      | "\$P" $R --config "\$T/opaque.ini"
cf-tf-zero      | 5 | opacity is zero everywhere           | -      | "\$P" $R --config "\$T/opzero.ini"
cf-tf-outside   | 5 | zero over the whole range            | -      | "\$P" $R --config "\$T/opoutside.ini"
cf-tf-point     | 5 | expected ',' or the end              | -      | "\$P" $R --config "\$T/oppoint.ini"
cf-xyz-alone    | 5 | gives xyz without q                  | -      | "\$P" $R --config "\$T/xyzonly.ini"
cf-procs        | 5 | processor list '4-2'                 | -      | "\$P" $R --config "\$T/procs.ini"
cf-data-missing | 3 | nothere.xyz: cannot open             | -      | "\$P" $R --config "\$T/missingdata.ini"
cf-data-nan     | 4 | coordinates are not finite           | -      | "\$P" $R --config "\$T/nan.ini"
# --- flags
fl-unknown      | 2 | unknown flag '--bogus'               | -      | "\$P" $R --bogus
fl-single-dash  | 2 | flags are written --name             | -      | "\$P" $R -w 4
fl-no-value     | 2 | flag '--height' needs a value        | -      | "\$P" render --out "\$O/o.png" --height
fl-value-flag   | 2 | found the flag '--stats'             | -      | "\$P" render --out --stats "\$O/s.json"
fl-equals       | 2 | expected the value after a space     | -      | "\$P" $R --threads=2
fl-twice        | 2 | flag '--width' given twice           | -      | "\$P" $R --width 8
fl-threads-0    | 2 | '--threads': 0 out of range: expected 1 to 256 | - | "\$P" $R --threads 0
fl-threads-neg  | 2 | '--threads': -4 out of range         | -      | "\$P" $R --threads -4
fl-threads-huge | 2 | '--threads': 100000 out of range     | -      | "\$P" $R --threads 100000
fl-threads-ovf  | 2 | expected an integer, found '99999999999999999999' | - | "\$P" $R --threads 99999999999999999999
fl-threads-text | 2 | expected an integer, found 'many'    | -      | "\$P" $R --threads many
fl-threads-mixed| 2 | expected an integer, found '2x'      | -      | "\$P" $R --threads 2x
fl-width-0      | 2 | '--width': 0 out of range            | -      | "\$P" render --width 0 --out "\$O/o.png"
fl-stray        | 2 | unexpected argument 'extra'          | -      | "\$P" $R extra
fl-command      | 2 | unknown command 'paint'              | -      | "\$P" paint
fl-xyz-alone    | 2 | --xyz and --q go together            | -      | "\$P" $R --xyz "\$G"
fl-function     | 2 | unknown function 'vorticity'         | -      | "\$P" $R --function vorticity
fl-gamma        | 2 | '--gamma': 0.5 out of range          | -      | "\$P" $R --gamma 0.5
fl-weighting    | 2 | expected 'distance' or 'equal'       | -      | "\$P" $R --weighting heavy
fl-planes       | 2 | expected auto, stored or computed, found 'packed' | - | "\$P" $R --planes packed
fl-float-patch  | 5 | engine = simd-float walks intersect = plane (the paper's planes, every sampling) and watertight, found intersect = patch, sampling = trilinear | - | "\$P" $R --engine simd-float --intersect patch --sampling trilinear
fl-simd-embree  | 5 | engine = simd walks intersect = plane, plane-double, patch and watertight, sampling face, trilinear or preintegrated, found intersect = embree | - | "\$P" $R --engine simd --intersect embree
fl-float-sse    | 5 | engine = simd-float runs AVX2 lanes, found [render] simd = sse | - | "\$P" $R --engine simd-float --simd sse --intersect plane --sampling face
fl-engine       | 2 | expected scalar, simd, simd-float or auto, found 'gpu' | - | "\$P" $R --engine gpu
fl-block-neg    | 2 | '--block': -1 out of range           | -      | "\$P" $R --block -1
fl-same-out     | 2 | both name                            | -      | "\$P" render --width 16 --height 16 --out "\$O/x" --stats "\$O/x"
fl-field-no-q   | 2 | found no --q                         | -      | "\$P" field --out "\$O/f.raw"
fl-field-no-out | 2 | found no --out                       | -      | "\$P" field --q "\$Q"
fl-gen-model    | 2 | expected the model name 'bluntfin'   | -      | "\$P" gen cube --out "\$O/g"
fl-gen-dims     | 2 | '--dims': expected NIxNJxNK          | -      | "\$P" gen bluntfin --dims 4x4x4x --out "\$O/g"
fl-gen-dims-low | 2 | '--dims': expected NIxNJxNK          | -      | "\$P" gen bluntfin --dims 3x4x4 --out "\$O/g"
fl-gen-dims-ovf | 2 | '--dims': expected NIxNJxNK          | -      | "\$P" gen bluntfin --dims 99999999999x4x4 --out "\$O/g"
fl-gen-no-out   | 2 | expected --out PREFIX                | -      | "\$P" gen bluntfin
# --- files other tools wrote (extwrite); the CGNS, ASCII and .p3d readers
asc-cut         | 4 | asccut.xyz: ASCII PLOT3D grid file of 2086 numbers: expected 2275 | ext | "\$P" $R --xyz "\$X/asccut.xyz" --q "\$X/asc.q" --blocks all
asc-2d          | 4 | asc2d.xyz: an ASCII PLOT3D grid file of 2-D | ext | "\$P" $R --xyz "\$X/asc2d.xyz" --q "\$X/asc.q"
p3-2d-binary    | 4 | bin2d.xyz: a 2-D PLOT3D grid file (plain little-endian single-grid, float32, 9 x 7) | ext | "\$P" $R --xyz "\$X/bin2d.xyz" --q "\$X/asc.q"
asc-word        | 4 | word.xyz: line 4: 'zero' is not a number | - | "\$P" $R --xyz "\$T/word.xyz" --q "\$Q"
asc-as-q        | 4 | asc.xyz: ASCII PLOT3D solution file of 2275 numbers | ext | "\$P" $R --xyz "\$X/asc.xyz" --q "\$X/asc.xyz"
cgns-unstr      | 4 | unstr.cgns: zone 1 ('tets') is Unstructured: expected a Structured zone | ext | "\$P" $R --file "\$X/unstr.cgns"
cgns-unstr-conv | 4 | zone 1 ('tets') is Unstructured | ext | "\$P" convert "\$X/unstr.cgns" "\$O/u.vtm"
p3d-missing     | 3 | missing.p3d: time step 0 (time 0) names | ext | "\$P" $R --file "\$X/missing.p3d"
p3d-missing-conv| 3 | nowhere.q: No such file or directory: expected a PLOT3D solution file | ext | "\$P" convert "\$X/missing.p3d" "\$O/m.cgns"
p3d-2d          | 4 | twod.p3d: "2D" is true: expected 3-D grids | ext | "\$P" $R --file "\$X/twod.p3d"
p3d-flags       | 4 | "byte-order" is big but | ext | "\$P" $R --file "\$X/wrongflags.p3d"
p3d-step        | 2 | case.p3d: time step 5: expected 0 to 1 | ext | "\$P" $R --file "\$X/case.p3d" --timestep 5
p3d-cut         | 4 | cut.p3d:1: not JSON | - | "\$P" $R --file "\$T/cut.p3d"
p3d-key         | 4 | key.p3d: unknown key "colour" | - | "\$P" $R --file "\$T/key.p3d"
step-not-p3d    | 2 | time step 1 asked for, but a CGNS file holds one | ext | "\$P" $R --file "\$X/adf.cgns" --timestep 1
files-missing   | 3 | nothere.vts: cannot open | ext | "\$P" $R --files "\$X/adf.cgns, \$T/nothere.vts"
files-empty-item| 5 | an empty item | - | "\$P" $R --config "\$T/filesempty.ini"
files-and-file  | 5 | gives files and file | - | "\$P" $R --config "\$T/filesboth.ini"
files-and-flag  | 2 | --files and --xyz both name data | - | "\$P" $R --files "\$G + \$Q" --xyz "\$G" --q "\$Q"
# --- outputs (the PNG goes to \$O, so a failing stats file must not leave it)
out-no-folder   | 6 | folder '$T/nope' does not exist      | -      | "\$P" render --width 16 --height 16 --out "\$T/nope/o.png"
out-under-file  | 6 | '$T/afile' is not a folder           | -      | "\$P" render --width 16 --height 16 --out "\$T/afile/o.png"
out-is-folder   | 6 | is a folder                          | -      | "\$P" render --width 16 --height 16 --out "\$T/adir"
out-slash       | 6 | names a folder                       | -      | "\$P" render --width 16 --height 16 --out "\$O/"
out-empty       | 2 | '--out' needs a value                | -      | "\$P" render --width 16 --height 16 --out ''
out-stats-folder| 6 | folder '$T/nope' does not exist      | -      | "\$P" render --width 16 --height 16 --out "\$O/o.png" --stats "\$T/nope/s.json"
out-stats-full  | 6 | No space left on device              | -      | "\$P" render --width 16 --height 16 --out "\$O/o.png" --stats /dev/full
out-png-full    | 6 | No space left on device              | -      | "\$P" render --width 16 --height 16 --out /dev/full --stats "\$O/s.json"
out-field-full  | 6 | No space left on device              | -      | "\$P" field --q "\$Q" --out /dev/full
out-field-folder| 6 | does not exist                       | -      | "\$P" field --q "\$Q" --out "\$T/nope/f.raw"
out-gen-folder  | 6 | does not exist                       | -      | "\$P" gen bluntfin --dims 4x4x4 --out "\$T/nope/g"
out-fail-render | 5 | view sees no part of the grid        | -      | "\$P" render --config "\$T/blind.ini" --out "\$O/o.png" --stats "\$O/s.json"
out-read-only   | 6 | Read-only file system                | mount  | "\$P" render --width 16 --height 16 --out "\$T/ro/o.png"
out-stats-ro    | 6 | Read-only file system                | mount  | "\$P" render --width 16 --height 16 --out "\$O/o.png" --stats "\$T/ro/s.json"
out-disk-full   | 6 | No space left on device              | mount  | "\$P" render --width 400 --height 400 --out "\$T/tiny/o.png"
out-gen-full    | 6 | No space left on device              | mount  | "\$P" gen bluntfin --dims 40x32x32 --out "\$T/tiny/g"
out-stats-tiny  | 6 | No space left on device              | mount  | dd if=/dev/zero of="\$T/tiny/fill" bs=1k 2>/dev/null; "\$P" render --width 16 --height 16 --out "\$O/o.png" --stats "\$T/tiny/s.json"; st=\$?; rm -f "\$T/tiny/fill"; (exit \$st)
out-permission  | 6 | Permission denied                    | nobody | \$NOBODY "\$P" render --width 16 --height 16 --out "\$T/locked/o.png"
EOF

# ------------------------------------------------------------ an interrupted render
# SIGTERM while the render runs (its temporaries exist from the start):
# neither the PNG nor the stats file nor a temporary may be left.
"$P" render --width 1500 --height 1500 --threads 1 --out "$O/big.png" --stats "$O/big.json" > /dev/null 2>&1 &
pid=$!
n=0
while [ $n -lt 200 ] && ! ls -A "$O" 2> /dev/null | grep -q tmp; do sleep 0.05; n=$((n + 1)); done
kill -TERM "$pid" 2> /dev/null
wait "$pid" 2> /dev/null; got=$?
left=$(ls -A "$O")
if [ "$got" -eq 143 ] && [ -z "$left" ]; then
  echo "ok   interrupted: killed by SIGTERM (143), nothing left"; passed=$((passed + 1))
elif [ "$got" -eq 0 ]; then
  echo "skip interrupted: the render finished before the signal"; skipped=$((skipped + 1)); rm -rf "$O"/*
else
  echo "FAIL interrupted: status $got, left: $left"; fails=$((fails + 1)); failed="$failed interrupted"
fi

# ------------------------------------------------------------ good runs still work
if "$P" render --width 16 --height 16 --out "$O/o.png" --stats "$O/s.json" > /dev/null 2>&1 &&
   [ -s "$O/o.png" ] && [ -s "$O/s.json" ] && [ "$(ls -A "$O" | wc -l)" -eq 2 ] &&
   [ "$(stat -c %a "$O/o.png")" = 644 ]; then
  echo "ok   good render: PNG and stats, mode 644, no temporaries"; passed=$((passed + 1))
else
  echo "FAIL good render: $(ls -lA "$O")"; fails=$((fails + 1)); failed="$failed good-render"
fi
rm -rf "$O"/*
if "$P" render --width 16 --height 16 --out /dev/null --stats /dev/stdout > "$T/stdout" 2>&1 &&
   grep -q '"pixels_covered"' "$T/stdout" && [ -c /dev/null ] && [ -z "$(ls -A "$O")" ]; then
  echo "ok   devices: --out /dev/null --stats /dev/stdout written in place"; passed=$((passed + 1))
else
  echo "FAIL devices: /dev/null or /dev/stdout"; fails=$((fails + 1)); failed="$failed devices"
fi
ln -s "$O/target.png" "$O/link.png"; : > "$O/target.png"
if "$P" render --width 16 --height 16 --out "$O/link.png" > /dev/null 2>&1 && [ -L "$O/link.png" ] && [ -s "$O/target.png" ]; then
  echo "ok   symlink: the link kept, its target written"; passed=$((passed + 1))
else
  echo "FAIL symlink: $(ls -lA "$O")"; fails=$((fails + 1)); failed="$failed symlink"
fi
rm -rf "$O"/*

# a path with a quote and a backslash stays valid JSON in the stats file
W="$T/we\"ir\\d"
if "$P" gen bluntfin --dims 6x5x4 --out "$W" > /dev/null 2>&1 &&
   "$P" render --xyz "$W.xyz" --q "$W.q" --width 16 --height 16 --out "$O/o.png" --stats "$O/s.json" > /dev/null 2>&1 &&
   grep -q 'we\\"ir\\\\d' "$O/s.json"; then
  echo "ok   json: a quote and a backslash in a path are escaped in the stats"; passed=$((passed + 1))
else
  echo "FAIL json: $(grep source "$O/s.json" 2> /dev/null)"; fails=$((fails + 1)); failed="$failed json"
fi
rm -rf "$O"/*

echo "badinput: $passed passed, $fails failed, $skipped skipped"
[ "$fails" -eq 0 ] || { echo "failed rows:$failed"; exit 1; }
exit 0
