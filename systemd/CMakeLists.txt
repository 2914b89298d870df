# The systemd units (templates: ExecStart=, the config and doc paths are
# filled in at install time for the prefix installed under) and the
# sysusers file. Directories: cmake/SoftgraspInstallPaths.cmake.
set(SOFTGRASP_UNIT_TEMPLATES
  ${CMAKE_CURRENT_SOURCE_DIR}/softgraspd.service.in
  ${CMAKE_CURRENT_SOURCE_DIR}/softgrasp-cell.target.in
  ${CMAKE_CURRENT_SOURCE_DIR}/softgrasp-camera@.service.in
  ${CMAKE_CURRENT_SOURCE_DIR}/softgrasp-arm@.service.in)
install(CODE "
  include(\"${SOFTGRASP_INSTALL_SCRIPT}\")
  softgrasp_install_configured(UNIT \"\" \"${SOFTGRASP_UNIT_TEMPLATES}\")
  softgrasp_install_plain(SYSUSERS \"\" RENAME softgrasp.conf \"${CMAKE_CURRENT_SOURCE_DIR}/softgrasp.sysusers\")
")

# `systemd-analyze verify` on the units as the build tree would run them
# (softgraspd from this build); verify-units.sh explains the flags. The
# install test verifies the installed units too.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SOFTGRASP_BUILD_TESTS AND SYSTEMD_ANALYZE)
  add_test(NAME systemd_units_verify
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify-units.sh ${CMAKE_CURRENT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/verify $<TARGET_FILE_DIR:softgraspd>)
  set_tests_properties(systemd_units_verify PROPERTIES LABELS "daemon;systemd" TIMEOUT 60)
endif()
