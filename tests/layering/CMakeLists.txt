# The dependency graph (SOFTGRASP_LAYERS, cmake/SoftgraspLibraries.cmake),
# checked at the include level, and both checks shown to fail when they
# should. Configure-time scripts only: no build needed, a few seconds.
add_test(NAME layering_includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME layering_includes_detects_violations
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/includes
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_include_violations.cmake)
add_test(NAME layering_configure_detects_violations
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/configure
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_configure_failure.cmake)
set_tests_properties(layering_includes layering_includes_detects_violations layering_configure_detects_violations
                     PROPERTIES LABELS layering TIMEOUT 120)
