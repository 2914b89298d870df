# messages: the daemon's plain, fixed-size samples (what the loop hands to the
# DDS publisher thread and what the command thread hands to the loop) and the
# cell configuration aggregates. Header-only; no DDS, no YAML here, so the
# loop, the DDS bridge and the config loader can each depend on it alone.
add_library(softgrasp_messages INTERFACE)
add_library(softgrasp::messages ALIAS softgrasp_messages)
target_include_directories(softgrasp_messages INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softgrasp_messages INTERFACE softgrasp::ipc)
