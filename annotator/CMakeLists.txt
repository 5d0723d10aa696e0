# imdial_annotator: the local web annotator (`imdial annotate`), a cpp-httplib server over the
# Label Studio Frontend. Depends on imdial_formats, imdial_converters (Label Studio task <-> record)
# and imdial_validators (every save is validated), and on cpp-httplib (Debian libcpp-httplib-dev,
# found through its pkg-config file).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMDIAL_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

add_library(imdial_annotator
  src/annotator.cc
  src/server.cc
)
target_include_directories(imdial_annotator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(imdial_annotator PROPERTIES EXPORT_NAME annotator)  # imdial::annotator in the CMake package
target_link_libraries(imdial_annotator
  PUBLIC imdial_formats
  PRIVATE imdial_converters imdial_validators PkgConfig::IMDIAL_HTTPLIB simdjson::simdjson)

# The Label Studio Frontend bundle (@heartexlabs/label-studio@1.4.0, pinned by package-lock.json)
# and playwright-core for the browser test: fetched from the npm registry at BUILD time into the
# build tree, never committed, served by the annotator from there (no CDN).
find_program(IMDIAL_NPM npm REQUIRED)
set(IMDIAL_ANNOTATOR_NPM_DIR "${CMAKE_BINARY_DIR}/annotator-web" CACHE INTERNAL "")
set(IMDIAL_LSF_DIR "${IMDIAL_ANNOTATOR_NPM_DIR}/node_modules/@heartexlabs/label-studio/build/static" CACHE INTERNAL "")
set(IMDIAL_ANNOTATOR_WEB_DIR "${CMAKE_CURRENT_SOURCE_DIR}/web" CACHE INTERNAL "")
set(_stamp "${IMDIAL_ANNOTATOR_NPM_DIR}/npm-ci.stamp")
file(MAKE_DIRECTORY "${IMDIAL_ANNOTATOR_NPM_DIR}")
# A stamp, not main.js, is the output: npm gives unpacked files a fixed 1985 mtime.
add_custom_command(
  OUTPUT "${_stamp}"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${IMDIAL_ANNOTATOR_NPM_DIR}"
  COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/package.json"
          "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json" "${IMDIAL_ANNOTATOR_NPM_DIR}/"
  COMMAND ${IMDIAL_NPM} ci --ignore-scripts --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch "${_stamp}"
  WORKING_DIRECTORY "${IMDIAL_ANNOTATOR_NPM_DIR}"
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/package.json" "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json"
  COMMENT "npm ci: Label Studio Frontend 1.4.0 and playwright-core into ${IMDIAL_ANNOTATOR_NPM_DIR}"
  VERBATIM)
add_custom_target(imdial_annotator_web ALL DEPENDS "${_stamp}")
add_dependencies(imdial_annotator imdial_annotator_web)
# What `imdial annotate` serves: the page and the bundle, at share/imdial/annotator/{web,lsf},
# installed and mirrored in the build tree (CMakeLists.txt, imdial_share).
imdial_share(annotator/web "${IMDIAL_ANNOTATOR_WEB_DIR}")
file(MAKE_DIRECTORY "${IMDIAL_LSF_DIR}")  # filled by npm ci at build time; the link is made now
imdial_share(annotator/lsf "${IMDIAL_LSF_DIR}")
# cpp-httplib's default listen backlog is 5: with dozens of browsers/clients reconnecting for
# every save (Connection: close), connections overflow the accept queue and fail with read
# errors under load. 128 is the usual somaxconn.
target_compile_definitions(imdial_annotator PRIVATE CPPHTTPLIB_LISTEN_BACKLOG=128)
