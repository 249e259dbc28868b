# Run at every build (cmake -P): the code identity of each task kind, the SHA-256 of the
# sources its results depend on (relative path and content of each, in path order), into
# OUT as granflow::build::code_identity(kind). OUT is rewritten only when an identity
# changed, so an unchanged tree recompiles nothing.
# Inputs: -DSOURCE_DIR=... -DINPUTS=<file setting GRANFLOW_CODE_KINDS and, per kind K,
# GRANFLOW_CODE_K: the files, relative to SOURCE_DIR> -DOUT=...
include(${INPUTS})
set(body "")
foreach(kind IN LISTS GRANFLOW_CODE_KINDS)
  set(files ${GRANFLOW_CODE_${kind}})
  list(SORT files)
  set(listing "")
  foreach(f IN LISTS files)
    if(EXISTS ${SOURCE_DIR}/${f})
      file(SHA256 ${SOURCE_DIR}/${f} h)
    else()
      set(h "missing")  # a deleted source: the configure re-globs at the next build
    endif()
    string(APPEND listing "${f} ${h}\n")
  endforeach()
  string(SHA256 id "${listing}")
  string(APPEND body "  if (kind == \"${kind}\") return \"${id}\";\n")
endforeach()
string(CONCAT text "// Generated at build time by cmake/code_identity.cmake.\n"
       "#include <string_view>\n\n"
       "namespace granflow::build {\n\n"
       "std::string_view code_identity(std::string_view kind) {\n" "${body}"
       "  return {};\n}\n\n"
       "}  // namespace granflow::build\n")
include(${CMAKE_CURRENT_LIST_DIR}/write_if_changed.cmake)
write_if_changed(${OUT} "${text}")
