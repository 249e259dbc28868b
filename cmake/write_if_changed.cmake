# write_if_changed(PATH TEXT): writes TEXT to PATH unless it already holds exactly that, so
# a file generated at every build keeps its timestamp (and recompiles nothing) when nothing
# changed. Used by the build-time scripts build_revision.cmake and code_identity.cmake.
function(write_if_changed path text)
  set(old "")
  if(EXISTS ${path})
    file(READ ${path} old)
  endif()
  if(NOT old STREQUAL text)
    file(WRITE ${path} "${text}")
  endif()
endfunction()
