# The include-level twin of softgrasp_check_layers(): no source or header
# of a library includes softgrasp/<Y>/... for a library Y that its row of
# SOFTGRASP_LAYERS (cmake/SoftgraspLibraries.cmake, the one table) does not
# allow. A library may include its own headers. Only the library code is
# checked (<folder>/include and <folder>/src); tests, benches and test
# support are exempt.
#
#   cmake -DSOURCE_DIR=<tree> -P cmake/check_layering.cmake   (ctest: layering_includes)
#
# A folder that looks like a library (lib*/, daemon/*/, drivers/*/ with an
# include/ or src/) but has no entry in the map below fails the check, so a
# new library is checked from its first commit.
cmake_minimum_required(VERSION 3.25)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "usage: cmake -DSOURCE_DIR=<source tree> -P check_layering.cmake")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/SoftgraspLibraries.cmake)

# folder=layer (the layer's row in SOFTGRASP_LAYERS). A folder that does not
# exist yet is skipped.
set(_folders
  libcore=core
  libqp=qp
  libfem=fem
  libcloud=cloud
  libplanner=planner
  libcontrol=control
  libsim=sim
  libvalidation=validation
  drivers/ipc=ipc
  drivers/can=can
  drivers/canopen=canopen
  drivers/canopen_sim=canopen_sim
  drivers/kinematics=kinematics
  drivers/arm=arm
  daemon/messages=messages
  daemon/config=config
  daemon/rt=rt
  daemon/loop=loop
  daemon/dds=dds
  daemon/softgraspd=daemon
  daemon/cli=cli)

set(_mapped "")
foreach(entry IN LISTS _folders)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 folder)
  list(APPEND _mapped "${folder}")
endforeach()

set(errors "")
file(GLOB _candidates LIST_DIRECTORIES true RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/lib*" "${SOURCE_DIR}/daemon/*"
     "${SOURCE_DIR}/drivers/*")
foreach(folder IN LISTS _candidates)
  if((IS_DIRECTORY "${SOURCE_DIR}/${folder}/include" OR IS_DIRECTORY "${SOURCE_DIR}/${folder}/src")
     AND NOT folder IN_LIST _mapped)
    list(APPEND errors "  ${folder}/: a library folder with no layer (add it to the map in cmake/check_layering.cmake)")
  endif()
endforeach()

set(checked 0)
foreach(entry IN LISTS _folders)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 folder)
  list(GET parts 1 layer)
  if(NOT IS_DIRECTORY "${SOURCE_DIR}/${folder}")
    continue()
  endif()
  _softgrasp_allowed(allowed ${layer})
  set(files "")
  foreach(sub include src)
    file(GLOB_RECURSE found "${SOURCE_DIR}/${folder}/${sub}/*.hpp" "${SOURCE_DIR}/${folder}/${sub}/*.h"
         "${SOURCE_DIR}/${folder}/${sub}/*.cpp" "${SOURCE_DIR}/${folder}/${sub}/*.cc" "${SOURCE_DIR}/${folder}/${sub}/*.ipp"
         "${SOURCE_DIR}/${folder}/${sub}/*.inl")
    list(APPEND files ${found})
  endforeach()
  list(SORT files)
  foreach(f IN LISTS files)
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${f}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]softgrasp/")
    foreach(line IN LISTS includes)
      if(NOT line MATCHES "[<\"](softgrasp/([A-Za-z0-9_]+)/[^>\"]*)[>\"]")
        continue()
      endif()
      set(header "${CMAKE_MATCH_1}")
      set(used "${CMAKE_MATCH_2}")
      if(used STREQUAL layer OR used IN_LIST allowed)
        continue()
      endif()
      file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
      list(JOIN allowed ", " allowed_text)
      if(allowed_text STREQUAL "")
        set(allowed_text "none")
      endif()
      list(APPEND errors "  ${rel} (${layer}) includes ${header}, but ${layer} may use only: ${allowed_text}")
    endforeach()
  endforeach()
endforeach()

if(errors)
  list(JOIN errors "\n" text)
  message(FATAL_ERROR "softgrasp: a library includes a header it may not use "
                      "(SOFTGRASP_LAYERS in cmake/SoftgraspLibraries.cmake, docs/design.md):\n${text}")
endif()
message(STATUS "softgrasp layering: ${checked} files of library code include only what their rows allow")
