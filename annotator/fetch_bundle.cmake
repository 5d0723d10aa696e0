# cmake -DSOURCE=annotator -DCACHE=DIR -P fetch_bundle.cmake: the Label Studio Frontend bundle and
# playwright-core, pinned by SOURCE/package-lock.json, installed by `npm ci` into the machine's
# cache folder CACHE (one per lock file: its name is the lock file's hash) unless it is there
# already, so the normal, sanitizer and fuzz build trees fetch it once between them. A lock
# serialises trees that build at the same time. Offline with an empty cache it fails, saying so;
# the imdial binary does not wait for it (annotator/README.md, "The bundle").
cmake_minimum_required(VERSION 3.22)
foreach(v SOURCE CACHE NPM)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "fetch_bundle.cmake needs -D${v}=...")
  endif()
endforeach()
file(MAKE_DIRECTORY "${CACHE}")
file(LOCK "${CACHE}.lock" GUARD PROCESS TIMEOUT 1800 RESULT_VARIABLE locked)
if(NOT locked EQUAL 0)
  message(FATAL_ERROR "cannot lock ${CACHE}.lock: ${locked}")
endif()
if(EXISTS "${CACHE}/npm-ci.stamp")
  return()
endif()
file(REMOVE_RECURSE "${CACHE}/node_modules")
file(COPY "${SOURCE}/package.json" "${SOURCE}/package-lock.json" DESTINATION "${CACHE}")
execute_process(COMMAND "${NPM}" ci --ignore-scripts --no-audit --no-fund --loglevel=error
                WORKING_DIRECTORY "${CACHE}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(REMOVE_RECURSE "${CACHE}/node_modules")
  message(FATAL_ERROR "npm ci failed (${rc}) in ${CACHE}: the annotator's Label Studio Frontend bundle could not be "
                      "fetched (offline?). The imdial binary still builds (`cmake --build BUILD --target imdial`); "
                      "`imdial annotate` needs the bundle: build again online, or configure with -DIMDIAL_ANNOTATOR=OFF.")
endif()
file(TOUCH "${CACHE}/npm-ci.stamp")
