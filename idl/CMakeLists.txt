# idl/: the DDS topic types. idlc (Cyclone DDS 0.10, Debian cyclonedds-tools)
# generates C types and topic descriptors into the build tree; the daemon's
# thin C++ layer (daemon/dds) converts them from/to the daemon-side samples.
find_package(CycloneDDS REQUIRED)

idlc_generate(TARGET softgrasp_idl_generated
              FILES ${CMAKE_CURRENT_SOURCE_DIR}/softgrasp.idl
              DEFAULT_EXTENSIBILITY final)

# idlc_generate gives an INTERFACE library carrying the generated .c as a
# source; wrap it in a real static library so the types are compiled once.
add_library(softgrasp_idl STATIC ${CMAKE_CURRENT_BINARY_DIR}/softgrasp.c)
add_library(softgrasp::idl ALIAS softgrasp_idl)
add_dependencies(softgrasp_idl softgrasp_idl_generated)
# Generated code: SYSTEM so its warnings never fail the build.
target_include_directories(softgrasp_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(softgrasp_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(softgrasp_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
