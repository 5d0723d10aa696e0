# imdial_annotator: the local web annotator (`imdial annotate`), a cpp-httplib server over the
# Label Studio Frontend. Depends on imdial_formats, imdial_converters (Label Studio task <-> record)
# and imdial_validators (every save is validated), and on cpp-httplib (Debian libcpp-httplib-dev,
# found through its pkg-config file).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMDIAL_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

imdial_library(annotator
  src/annotator.cc
  src/server.cc
)
target_link_libraries(imdial_annotator
  PUBLIC imdial_formats
  PRIVATE imdial_converters imdial_validators PkgConfig::IMDIAL_HTTPLIB simdjson::simdjson)

# The Label Studio Frontend bundle (@heartexlabs/label-studio@1.4.0, pinned by package-lock.json)
# and playwright-core for the browser test: fetched from the npm registry at build time, never
# committed, served by the annotator itself (no CDN). They are kept in one folder per machine and
# lock file (fetch_bundle.cmake), which every build tree of the machine uses: the normal, the
# sanitizer and the fuzz trees fetch it once between them. The imdial binary does not depend on
# the fetch, so an offline build with an empty cache still builds it; the fetch fails, saying so.
find_program(IMDIAL_NPM npm REQUIRED)
file(SHA256 "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json" _lock_hash)
string(SUBSTRING "${_lock_hash}" 0 16 _lock_hash)
if(NOT "$ENV{XDG_CACHE_HOME}" STREQUAL "")
  set(_cache_root "$ENV{XDG_CACHE_HOME}/imdial")
elseif(NOT "$ENV{HOME}" STREQUAL "")
  set(_cache_root "$ENV{HOME}/.cache/imdial")
else()
  set(_cache_root "${CMAKE_BINARY_DIR}")
endif()
set(IMDIAL_NPM_CACHE_DIR "${_cache_root}/annotator-web" CACHE PATH
    "Where the annotator's npm bundle is kept, one folder per package-lock.json, for every build tree of the machine")
set(IMDIAL_ANNOTATOR_NPM_DIR "${IMDIAL_NPM_CACHE_DIR}/${_lock_hash}" CACHE INTERNAL "")
set(IMDIAL_LSF_DIR "${IMDIAL_ANNOTATOR_NPM_DIR}/node_modules/@heartexlabs/label-studio/build/static" CACHE INTERNAL "")
set(IMDIAL_ANNOTATOR_WEB_DIR "${CMAKE_CURRENT_SOURCE_DIR}/web" CACHE INTERNAL "")
add_custom_target(imdial_annotator_web ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR} -DCACHE=${IMDIAL_ANNOTATOR_NPM_DIR} -DNPM=${IMDIAL_NPM}
          -P "${CMAKE_CURRENT_SOURCE_DIR}/fetch_bundle.cmake"
  COMMENT "The Label Studio Frontend 1.4.0 bundle and playwright-core in ${IMDIAL_ANNOTATOR_NPM_DIR} (npm ci once per machine)"
  VERBATIM)
# What `imdial annotate` serves: the page and the bundle, at share/imdial/annotator/{web,lsf},
# installed and mirrored in the build tree (CMakeLists.txt, imdial_share).
imdial_share(annotator/web "${IMDIAL_ANNOTATOR_WEB_DIR}")
file(MAKE_DIRECTORY "${IMDIAL_LSF_DIR}")  # filled by npm ci at build time; the link is made now
imdial_share(annotator/lsf "${IMDIAL_LSF_DIR}")
# cpp-httplib's default listen backlog is 5: with dozens of browsers/clients reconnecting for
# every save (Connection: close), connections overflow the accept queue and fail with read
# errors under load. 128 is the usual somaxconn.
target_compile_definitions(imdial_annotator PRIVATE CPPHTTPLIB_LISTEN_BACKLOG=128)
