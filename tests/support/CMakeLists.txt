# Test-only helpers shared by every test executable (softgrasp/test_support/).
add_library(softgrasp_test_support STATIC alloc_counter.cpp)
target_include_directories(softgrasp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(softgrasp_test_support PRIVATE softgrasp_warnings)
