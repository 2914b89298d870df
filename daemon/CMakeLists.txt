# daemon/: planner, controller loop, DDS bridge, softgraspd and the CLI.
# Order follows the dependencies: messages and planner first, the programs last.
add_subdirectory(messages)
add_subdirectory(planner)
foreach(sub rt dds loop softgraspd)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
add_subdirectory(cli)
