# The Debian package: `cpack -G DEB` in a build tree (README.md, "Install").
# It holds what `cmake --install --prefix /usr` installs: the programs in
# /usr/bin, data and docs under /usr/share, the example configs under
# /etc/softgrasp (conffiles), the units in systemd's unit directory and the
# sysusers file. Runtime dependencies come from dpkg-shlibdeps (dpkg-dev).
set(SOFTGRASP_DEB_MAINTAINER "softgrasp maintainers <softgrasp@example.org>" CACHE STRING
    "Maintainer field of the .deb (Name <address>)")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME softgrasp)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${SOFTGRASP_DEB_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "real-time inverse-FEM controller for robot-assisted soft-tissue manipulation")
# The long description, in lines under 80 columns as Debian wants them.
string(JOIN "\n" CPACK_PACKAGE_DESCRIPTION
  "softgrasp chooses where a robot should grasp soft tissue by an inverse"
  "finite-element model solved as a quadratic program, then drives the tissue"
  "to a target shape in a fixed-rate control loop. This package holds the"
  "control daemon softgraspd, the softgrasp command-line tools, example cell"
  "and Cyclone DDS configurations, scenes and targets, and the systemd units"
  "of a robot cell.")

# DESTDIR packaging with the prefix /usr, so that the install rules resolve
# /etc/softgrasp and systemd's directories as on the target system
# (cmake/SoftgraspInstallPaths.cmake); files are stripped as Debian ships them.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${SOFTGRASP_DEB_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The bench plots need matplotlib; CalculiX is only the validation
# reference (bench --source calculix), Gmsh only remakes the meshes.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "calculix-ccx, gmsh")

# conffiles: the example configs, as installed under the prefix /usr.
softgrasp_install_dirs(/usr SOFTGRASP_DEB)
set(_softgrasp_conffiles "")
foreach(f IN LISTS SOFTGRASP_CONFFILES)
  string(APPEND _softgrasp_conffiles "${SOFTGRASP_DEB_CONFIG_DIR}/${f}\n")
endforeach()
file(WRITE ${PROJECT_BINARY_DIR}/deb/conffiles "${_softgrasp_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_BINARY_DIR}/deb/conffiles
    ${PROJECT_SOURCE_DIR}/packaging/deb/postinst
    ${PROJECT_SOURCE_DIR}/packaging/deb/prerm
    ${PROJECT_SOURCE_DIR}/packaging/deb/postrm)
# Maintainer scripts 0755, conffiles 0644, whatever the checkout's modes.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
