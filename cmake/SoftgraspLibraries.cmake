# The libraries of softgrasp and which of them each may use: the dependency
# graph of docs/design.md ("Layout"), as the one table the build checks.
#
# A library is declared with softgrasp_add_library() in its folder; after
# every folder is added, softgrasp_check_layers() fails the configure step if
# a library (or a program) links a softgrasp library its row does not allow.
# The include-level twin of this check is the `layering` ctest
# (cmake/check_layering.cmake): no source file of a library includes a
# header of a library it may not use.

# Row: <library> <libraries it may use directly>. Lower rows may use higher
# ones, never the reverse. Programs are rows too (softgraspd must not link
# the validation code).
set(SOFTGRASP_LAYERS
  "core:"
  "qp:core"
  "fem:core"
  "cloud:core,fem"
  "planner:core,fem,qp,cloud"
  "control:core,qp"
  "sim:core,fem,qp,cloud,planner,control"
  "validation:core,fem,cloud,planner,sim"
  "idl:"
  "ipc:core"
  "can:core"
  "canopen:core,can"
  "canopen_sim:core,can,canopen"
  "kinematics:core"
  "messages:core,ipc"
  "rt:core,ipc,messages"
  "config:core,ipc,messages,qp,planner,rt"
  "loop:core,fem,qp,control,ipc,messages,config"
  "dds:core,idl,messages"
  "daemon:core,fem,qp,cloud,planner,control,ipc,messages,config,rt,loop,dds"
  "softgraspd:daemon,core,config,rt,loop,dds,ipc,fem"
  "cli:core,fem,qp,cloud,planner,control,sim,validation,ipc,messages,config,dds,idl"
  "arm:core,ipc,messages,rt,can,canopen,canopen_sim,kinematics"
  "softgrasp_arm:arm,core,ipc,messages,rt,can,canopen,canopen_sim,kinematics"
  CACHE INTERNAL "softgrasp library layers")

function(_softgrasp_allowed out name)
  foreach(row IN LISTS SOFTGRASP_LAYERS)
    string(REPLACE ":" ";" parts "${row}")
    list(GET parts 0 lib)
    if(lib STREQUAL name)
      list(LENGTH parts n)
      set(deps "")
      if(n GREATER 1)
        list(GET parts 1 deps)
        string(REPLACE "," ";" deps "${deps}")
      endif()
      set(${out} "${deps}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "softgrasp: '${name}' has no row in SOFTGRASP_LAYERS (cmake/SoftgraspLibraries.cmake)")
endfunction()

# softgrasp_add_library(<name> [STATIC|INTERFACE] SOURCES ... [PUBLIC ...] [PRIVATE ...] [INTERFACE ...])
# Makes target softgrasp_<name> (alias softgrasp::<name>) from the folder's
# include/ (public, headers under include/softgrasp/<name>/) and src/
# (private), with the project's warnings, and registers it for the layer check.
function(softgrasp_add_library name)
  cmake_parse_arguments(L "INTERFACE" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target softgrasp_${name})
  if(L_INTERFACE)
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${L_PUBLIC})
  else()
    add_library(${target} STATIC ${L_SOURCES})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE} softgrasp_warnings)
    target_compile_features(${target} PUBLIC cxx_std_23)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  add_library(softgrasp::${name} ALIAS ${target})
  set_property(GLOBAL APPEND PROPERTY SOFTGRASP_LAYERED_TARGETS "${target}=${name}")
endfunction()

# A program (or a non-library target) that the layer check covers as `layer`.
function(softgrasp_layer target layer)
  set_property(GLOBAL APPEND PROPERTY SOFTGRASP_LAYERED_TARGETS "${target}=${layer}")
endfunction()

function(softgrasp_check_layers)
  get_property(entries GLOBAL PROPERTY SOFTGRASP_LAYERED_TARGETS)
  set(errors "")
  foreach(entry IN LISTS entries)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 target)
    list(GET parts 1 layer)
    _softgrasp_allowed(allowed ${layer})
    get_target_property(type ${target} TYPE)
    set(links "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${target} LINK_LIBRARIES)
      if(direct)
        list(APPEND links ${direct})
      endif()
    endif()
    get_target_property(iface ${target} INTERFACE_LINK_LIBRARIES)
    if(iface)
      list(APPEND links ${iface})
    endif()
    foreach(link IN LISTS links)
      # $<LINK_ONLY:x> appears for PRIVATE links of static libraries.
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" link "${link}")
      if(link MATCHES "^softgrasp(::|_)(.+)$")
        set(dep ${CMAKE_MATCH_2})
        if(dep STREQUAL "warnings" OR dep STREQUAL "test_support")
          continue()
        endif()
        if(dep STREQUAL "daemon_core")
          set(dep daemon)
        endif()
        if(NOT dep IN_LIST allowed)
          list(APPEND errors "  ${target} (${layer}) links ${link}, but ${layer} may use only: ${allowed}")
        endif()
      endif()
    endforeach()
  endforeach()
  if(errors)
    list(JOIN errors "\n" text)
    message(FATAL_ERROR "softgrasp: a library reaches up the dependency graph "
                        "(cmake/SoftgraspLibraries.cmake, docs/design.md):\n${text}")
  endif()
endfunction()
