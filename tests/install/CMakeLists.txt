# Installing and packaging this build: `cmake --install` into scratch trees
# with the programs run from the installed tree alone, and `cpack -G DEB`
# with the package's metadata and contents (README.md, "Install"). Both use
# the build tree's install rules and binaries, so they run after a build;
# they share the build's install_manifest.txt, hence the lock.
add_test(NAME install_tree
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_install_tree.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_tree PROPERTIES LABELS install TIMEOUT 300 RESOURCE_LOCK softgrasp_install)

# cpack needs dpkg-shlibdeps (dpkg-dev, scripts/install-deps.sh).
add_test(NAME install_deb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb
                 ${PROJECT_VERSION})
set_tests_properties(install_deb PROPERTIES LABELS install TIMEOUT 600 RESOURCE_LOCK softgrasp_install)
