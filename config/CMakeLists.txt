# Installs the shipped data: scenes and targets under <datadir>/softgrasp,
# the example cell and DDS configs under <sysconfdir>/softgrasp
# (cmake/SoftgraspInstall.cmake). The install test checks that every file
# of these folders is installed, so a new one cannot be left out silently.

install(FILES
  scenes/README.md
  scenes/beam.geo scenes/beam.msh scenes/beam.yaml scenes/beam_coarse.msh scenes/beam_fine.msh
  scenes/liver.geo scenes/liver.msh scenes/liver.yaml scenes/liver_coarse.msh scenes/liver_fine.msh
  scenes/liver_fine.yaml scenes/liver_s51.yaml
  scenes/tissue.geo scenes/tissue.msh scenes/tissue.yaml
  DESTINATION ${CMAKE_INSTALL_DATADIR}/softgrasp/scenes)

install(FILES
  targets/README.md targets/liver_lift_cloud.ply targets/liver_lift_keypoints.csv
  DESTINATION ${CMAKE_INSTALL_DATADIR}/softgrasp/targets)

# /etc/softgrasp for the prefix /usr: resolved at install time.
# Every cell of cells/ (the development cell and the production example).
file(GLOB SOFTGRASP_CELL_CONFIGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cells/*.yaml)
# Every arm of arms/ (softgrasp-arm's configs; the unit starts arm-<name>.yaml).
file(GLOB SOFTGRASP_ARM_CONFIGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/arms/*.yaml)
set(SOFTGRASP_DDS_CONFIGS ${CMAKE_CURRENT_SOURCE_DIR}/dds/cell-production.xml
                          ${CMAKE_CURRENT_SOURCE_DIR}/dds/loopback.xml)
install(CODE "
  include(\"${SOFTGRASP_INSTALL_SCRIPT}\")
  softgrasp_install_cells(\"${SOFTGRASP_CELL_CONFIGS}\")
  softgrasp_install_plain(CONFIG dds \"${SOFTGRASP_DDS_CONFIGS}\")
  softgrasp_install_plain(CONFIG arms \"${SOFTGRASP_ARM_CONFIGS}\")
")

# The .deb marks them as conffiles (cmake/SoftgraspPackaging.cmake).
set(SOFTGRASP_CONFFILES "")
foreach(f IN LISTS SOFTGRASP_CELL_CONFIGS)
  cmake_path(GET f FILENAME name)
  list(APPEND SOFTGRASP_CONFFILES "cells/${name}")
endforeach()
foreach(f IN LISTS SOFTGRASP_DDS_CONFIGS)
  cmake_path(GET f FILENAME name)
  list(APPEND SOFTGRASP_CONFFILES "dds/${name}")
endforeach()
foreach(f IN LISTS SOFTGRASP_ARM_CONFIGS)
  cmake_path(GET f FILENAME name)
  list(APPEND SOFTGRASP_CONFFILES "arms/${name}")
endforeach()
set(SOFTGRASP_CONFFILES "${SOFTGRASP_CONFFILES}" PARENT_SCOPE)
