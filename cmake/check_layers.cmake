# The layers of ARCHITECTURE.md, checked at configure time: each library may link and include
# only the layers listed for it. Neither engine uses the other; the cross-check is the one
# library above both. A violation stops the configure with the edge that breaks the rule.
#
#   granflow_check_layer(<layer> <folder> ALLOWED <layer>...)
# <layer> is the short name (geometry, engine, ...): the target granflow_<layer>, whose
# sources and headers under <folder> may include only granflow/<allowed>/ and its own
# granflow/<layer>/ headers (and the generated granflow/*.hpp at the top).

function(granflow_check_layer layer folder)
  cmake_parse_arguments(ARG "" "" "ALLOWED" ${ARGN})
  set(all_layers geometry engine eddm analysis crosscheck workflow)
  set(target granflow_${layer})
  # Links: what the target declares, public and private.
  get_target_property(links ${target} LINK_LIBRARIES)
  get_target_property(iface ${target} INTERFACE_LINK_LIBRARIES)
  foreach(lib IN LISTS links iface)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
    string(REGEX REPLACE "^granflow::" "granflow_" lib "${lib}")
    if(lib MATCHES "^granflow_(.+)$")
      set(dep ${CMAKE_MATCH_1})
      if(NOT dep IN_LIST ARG_ALLOWED)
        message(FATAL_ERROR "layering: ${target} links granflow_${dep}; ${layer} may use only: "
                            "${ARG_ALLOWED} (ARCHITECTURE.md)")
      endif()
    endif()
  endforeach()
  # Includes: every source and header of the layer.
  file(GLOB_RECURSE files ${folder}/*.hpp ${folder}/*.cpp)
  foreach(file IN LISTS files)
    file(STRINGS ${file} includes REGEX "^#include \"granflow/[a-z_]+/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^#include \"granflow/([a-z_]+)/.*$" "\\1" dep "${line}")
      if(dep IN_LIST all_layers AND NOT dep STREQUAL layer AND NOT dep IN_LIST ARG_ALLOWED)
        file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${file})
        message(FATAL_ERROR "layering: ${rel} includes granflow/${dep}/; ${layer} may use "
                            "only: ${ARG_ALLOWED} (ARCHITECTURE.md)")
      endif()
    endforeach()
  endforeach()
endfunction()
