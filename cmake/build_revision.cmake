# Run at every build (cmake -P): writes the git revision of the source tree and whether it
# had uncommitted changes to tracked files into OUT, rewriting it only when that changed (so
# an unchanged tree recompiles nothing). Outside a git checkout both are "unknown".
# What the pipeline writes into the tree is not source: a published report (reports/) or
# a carried study's work directory (runs/, pruned as it goes) changed leaves a build clean.
# Inputs: -DSOURCE_DIR=... -DOUT=...
set(revision "unknown")
set(dirty "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse HEAD
                  OUTPUT_VARIABLE rev RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND rev MATCHES "^[0-9a-f]+$")
    set(revision ${rev})
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} status --porcelain
                            --untracked-files=no -- . ":(exclude)reports" ":(exclude)runs"
                    OUTPUT_VARIABLE changes RESULT_VARIABLE rc ERROR_QUIET)
    if(rc EQUAL 0)
      if(changes STREQUAL "")
        set(dirty "false")
      else()
        set(dirty "true")
      endif()
    endif()
  endif()
endif()
string(CONCAT text "// Generated at build time by cmake/build_revision.cmake.\n"
       "namespace granflow::build {\n"
       "const char* git_revision() { return \"${revision}\"; }\n"
       "const char* git_dirty() { return \"${dirty}\"; }\n"
       "}  // namespace granflow::build\n")
include(${CMAKE_CURRENT_LIST_DIR}/write_if_changed.cmake)
write_if_changed(${OUT} "${text}")
