// The translation unit of softgrasp_test_pch: the target exists to build
// the precompiled header every test executable reuses (CMakeLists.txt here).
