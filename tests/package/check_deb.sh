#!/usr/bin/env bash
# ctest `package.DebianPackage`: `cpack -G DEB` from the build folder, then the package's control
# file must list the Debian dependencies (the shared libraries found by dpkg-shlibdeps, and the
# -dev packages the CMake package needs) and its contents the installed layout.
#   tests/package/check_deb.sh BUILD_DIR [ANNOTATOR]   (0: built with -DIMDIAL_ANNOTATOR=OFF)
set -euo pipefail
build="$(cd "$1" && pwd)"
annotator="${2:-1}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/imdial-deb-test.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
(cd "$build" && cpack -G DEB -B "$tmp" > "$tmp/cpack.log" 2>&1) || fail "cpack: $(tail -5 "$tmp/cpack.log")"
deb="$(ls "$tmp"/imdial_*.deb)"
depends="$(dpkg-deb -f "$deb" Depends)"
for needed in libopencv-core libopencv-imgcodecs libcholmod libpcl-common libsimdjson libssl3 \
              libsimdjson-dev libopencv-dev libpcl-dev libsuitesparse-dev; do
  case ", $depends" in *", $needed"*) ;; *) fail "Depends lacks $needed: $depends" ;; esac
done
dpkg-deb -c "$deb" | awk '{print $NF}' > "$tmp/contents"
paths=(./usr/bin/imdial ./usr/share/imdial/data/labelstudio/imdial.xml ./usr/include/imdial/formats/record.h)
[ "$annotator" = 0 ] || paths+=(./usr/share/imdial/annotator/lsf/js/main.js ./usr/share/imdial/annotator/web/index.html)
for path in "${paths[@]}"; do
  grep -qx "$path" "$tmp/contents" || fail "the package lacks $path"
done
grep -q '/cmake/imdial/imdialConfig.cmake$' "$tmp/contents" || fail "the package lacks the CMake package file"
grep -q '/imdial/libimdial_image_codecs.so$' "$tmp/contents" || fail "the package lacks the image codecs module"
echo "$(basename "$deb"): Depends: $depends"
