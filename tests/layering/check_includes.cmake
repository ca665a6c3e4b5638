# cmake -DLIBSURVEY_DIR=... -P check_includes.cmake
# The build lets a module include only survey/<allowed module>/ headers; this
# catches the way around it: every quoted include in libsurvey is either
# "survey/<module>/<file>.h" or the name of a file in the including file's own
# folder (a module's private headers in src/<module>/), never a path.
file(GLOB_RECURSE files "${LIBSURVEY_DIR}/include/*.h" "${LIBSURVEY_DIR}/src/*.h"
     "${LIBSURVEY_DIR}/src/*.cc")
set(bad "")
set(count 0)
foreach(f ${files})
  get_filename_component(dir "${f}" DIRECTORY)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" path "${line}")
    math(EXPR count "${count} + 1")
    if(path MATCHES "^survey/[a-z_]+/[A-Za-z0-9_]+\\.h$")
      continue()
    endif()
    if(NOT path MATCHES "/" AND EXISTS "${dir}/${path}")
      continue()
    endif()
    file(RELATIVE_PATH rel "${LIBSURVEY_DIR}" "${f}")
    string(APPEND bad "  ${rel}: #include \"${path}\"\n")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "includes that bypass the module include roots:\n${bad}")
endif()
message(STATUS "${count} quoted includes checked: all survey/<module>/ or same-folder")
