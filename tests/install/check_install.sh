#!/usr/bin/env bash
# ctest `install.RunsFromAMovedPrefix`: `cmake --install BUILD --prefix P`, then P moved to another
# folder, and the installed imdial used from there on copies of the sample's files: labelstudio
# config, ingest (the image codecs module), validate (the word lists), export (the prompts),
# train-baseline + run, and annotate (the page and the Label Studio Frontend bundle). The installed
# files must not name the source or the build folder, so nothing can reach either tree.
# The Python module, when built, is imported from the moved prefix's site-packages and reads,
# validates, makes training rows (the installed prompts) and decodes an image (the codecs module).
#   tests/install/check_install.sh BUILD_DIR SOURCE_DIR [BINDIR LIBDIR DATADIR ANNOTATOR PYDIR PYTHON]
# (GNUInstallDirs' names; ANNOTATOR 0 for a build with -DIMDIAL_ANNOTATOR=OFF, whose annotate must
# then say it was left out; PYDIR the module's folder under the prefix, empty when not built.)
set -euo pipefail
build="$(cd "$1" && pwd)"
src="$(cd "$2" && pwd)"
bindir="${3:-bin}" libdir="${4:-lib}" datadir="${5:-share}" annotator="${6:-1}" pydir="${7:-}" python="${8:-python3}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/imdial-install-test.XXXXXX")"
server=""
cleanup() {
  if [ -n "$server" ]; then kill "$server" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/installed" --strip > "$tmp/install.log" || fail "cmake --install: $(tail -3 "$tmp/install.log")"
mv "$tmp/installed" "$tmp/moved"
P="$tmp/moved"
imdial="$P/$bindir/imdial"
[ -x "$imdial" ] || fail "no $imdial"

# Nothing the program runs with names the trees it came from (the lookups used to be compiled-in
# paths). The static archives keep their debug information, which names the sources: they are
# for building against, not read at run time. A sanitizer build's binary names its source files
# (AddressSanitizer's records of globals), so there only the folders a lookup would use count.
names=("$src" "$build")
if grep -qa __asan_init "$imdial"; then
  names=("$src/data" "$src/annotator/web" "$build/annotator-web" "$build/$libdir" "$build/$datadir")
fi
for tree in "${names[@]}"; do
  if grep -rlaF "$tree" "$P/$bindir" "$P/$libdir/imdial" "$P/$datadir/imdial" ${pydir:+"$P/$pydir"} > "$tmp/named"; then
    fail "installed files name $tree: $(head -3 "$tmp/named" | tr '\n' ' ')"
  fi
done

# The inputs, copied out of the source tree; the commands run in a scratch folder.
mkdir -p "$tmp/work" && cp -r "$src/data/sample/images" "$src/data/sample/labelstudio-export.json" "$tmp/work/"
cd "$tmp/work"
unset IMDIAL_DATA_DIR IMDIAL_IMAGE_CODECS

"$imdial" labelstudio config > config.xml || fail "labelstudio config"
cmp -s config.xml "$P/$datadir/imdial/data/labelstudio/imdial.xml" || fail "labelstudio config is not the installed imdial.xml"
"$imdial" ingest labelstudio labelstudio-export.json --images images -o sample.imdial.jsonl 2> ingest.err \
  || fail "ingest: $(cat ingest.err)"
"$imdial" validate sample.imdial.jsonl --images > validate.out 2>&1 || fail "validate: $(tail -3 validate.out)"
"$imdial" export all sample.imdial.jsonl -o train-files --compat reference > export.out 2>&1 || fail "export: $(tail -3 export.out)"
[ -s train-files/train_vg.tsv ] || [ -n "$(ls train-files/*_vg.tsv 2>/dev/null)" ] || fail "export wrote no VG file"
"$imdial" train-baseline sample.imdial.jsonl -o model.json > /dev/null || fail "train-baseline"
"$imdial" run sample.imdial.jsonl --modules baseline:model.json --user oracle -o traces.jsonl > /dev/null || fail "run"
[ -s traces.jsonl ] || fail "run wrote no traces"
if [ -n "$pydir" ]; then
  PYTHONPATH="$P/$pydir" "$python" - > python.out 2>&1 <<'EOF' || fail "import imdial from the prefix: $(tail -5 python.out)"
import os
import imdial
assert imdial.__file__.startswith(os.environ["PYTHONPATH"]), imdial.__file__
records = imdial.read("sample.imdial.jsonl")
assert imdial.validate("sample.imdial.jsonl") == []
rows = imdial.training_examples(records, "vg", dataset="sample.imdial.jsonl", compat="reference")
assert rows and rows[0]["target"].startswith("<bin_")
assert imdial.read_image(rows[0]["image"]).shape == (480, 640, 3)
EOF
fi

if [ "$annotator" = 0 ]; then
  if "$imdial" annotate sample.imdial.jsonl --images images > annotate.out 2>&1; then fail "annotate ran in a build without it"; fi
  grep -q "built without the annotator" annotate.out || fail "annotate without the annotator: $(cat annotate.out)"
  echo "installed into a moved prefix: every command ran from it (built without the annotator)"
  exit 0
fi
# annotate: serve, wait for its URL line (generous ceiling, fails loudly), fetch the page and the bundle.
"$imdial" annotate sample.imdial.jsonl --images images --port 0 > annotate.out 2>&1 &
server=$!
url=""
for _ in $(seq 1 600); do
  url="$(sed -n 's/^imdial annotate: serving at \([^ ]*\).*/\1/p' annotate.out)"
  [ -n "$url" ] && break
  kill -0 "$server" 2>/dev/null || fail "annotate exited: $(cat annotate.out)"
  sleep 0.1
done
[ -n "$url" ] || fail "annotate printed no URL in 60 s: $(cat annotate.out)"
url="${url%/}"
curl -sf "$url/" > page.html || fail "annotate: GET / failed"
grep -q "<html" page.html || fail "annotate: / is not the page"
for served in "lsf/main.js js/main.js" "lsf/main.css css/main.css"; do
  set -- $served  # URL path, file in the bundle
  curl -sf "$url/$1" -o got || fail "annotate: GET /$1 failed"
  cmp -s got "$P/$datadir/imdial/annotator/lsf/$2" || fail "annotate: /$1 is not the installed bundle's $2"
done
echo "installed into a moved prefix: every command ran from it"
