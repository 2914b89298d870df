# The absolute install directories of softgrasp for a given prefix, and the
# helpers that install files configured with them. Included at configure
# time (cmake/SoftgraspInstall.cmake) and again at install time by the
# install(CODE) rules, because the prefix is only known for sure then:
# `cmake --install --prefix P` and cpack (prefix /usr) both override the
# configured CMAKE_INSTALL_PREFIX, and a file that names an installed path
# (a unit's ExecStart=, the example cell's scene) must name the one it is
# really installed under.
#
# Expects, set by the includer (cmake/SoftgraspInstall.cmake writes them for
# install time into softgrasp_install_config.cmake):
#   SOFTGRASP_INSTALL_BINDIR, _DATAROOTDIR, _DOCDIR, _SYSCONFDIR: the
#     GNUInstallDirs values (relative to the prefix, or absolute if the user
#     gave absolute ones);
#   SOFTGRASP_SYSTEMD_UNIT_DIR, SOFTGRASP_SYSUSERS_DIR: user overrides
#     (empty: automatic);
#   SOFTGRASP_SYSTEMD_PC_PREFIX, _PC_UNIT_DIR, _PC_SYSUSERS_DIR: what
#     pkg-config's systemd.pc says (empty when there is none);
#   SOFTGRASP_INSTALL_STAGING: a build-tree directory for configured copies.

# An install directory `dir` (relative to `prefix`, or absolute) as an absolute path.
function(_softgrasp_under_prefix out prefix dir)
  if(IS_ABSOLUTE "${dir}")
    set(path "${dir}")
  else()
    set(path "${prefix}/${dir}")
  endif()
  cmake_path(NORMAL_PATH path)
  string(REGEX REPLACE "(.)/+$" "\\1" path "${path}")
  set(${out} "${path}" PARENT_SCOPE)
endfunction()

# softgrasp_install_dirs(<prefix> <var-prefix>) sets, all absolute:
#   <var-prefix>_BIN_DIR       programs (softgraspd, softgrasp)
#   <var-prefix>_DATA_DIR      shipped data: scenes/, targets/, the plot script
#   <var-prefix>_DOC_DIR       documentation
#   <var-prefix>_CONFIG_DIR    the example configs: cells/, dds/ (/etc/softgrasp for the prefix /usr)
#   <var-prefix>_UNIT_DIR      systemd system units
#   <var-prefix>_SYSUSERS_DIR  sysusers.d
function(softgrasp_install_dirs prefix var)
  cmake_path(NORMAL_PATH prefix)
  string(REGEX REPLACE "(.)/+$" "\\1" prefix "${prefix}")
  _softgrasp_under_prefix(bin "${prefix}" "${SOFTGRASP_INSTALL_BINDIR}")
  _softgrasp_under_prefix(data "${prefix}" "${SOFTGRASP_INSTALL_DATAROOTDIR}/softgrasp")
  _softgrasp_under_prefix(doc "${prefix}" "${SOFTGRASP_INSTALL_DOCDIR}")

  # GNUInstallDirs' rule for SYSCONFDIR, applied to this prefix: /usr and /
  # use /etc, /opt/<pkg> uses /etc/opt/<pkg>, any other prefix <prefix>/etc.
  set(sysconf "${SOFTGRASP_INSTALL_SYSCONFDIR}")
  if(NOT IS_ABSOLUTE "${sysconf}")
    if(prefix STREQUAL "/usr" OR prefix STREQUAL "/")
      set(sysconf "/${sysconf}")
    elseif(prefix MATCHES "^/opt/(.+)$")
      set(sysconf "/${sysconf}/opt/${CMAKE_MATCH_1}")
    endif()
  endif()
  _softgrasp_under_prefix(config "${prefix}" "${sysconf}/softgrasp")

  # systemd's own directories (systemd.pc: /lib/systemd/system and
  # /usr/lib/sysusers.d on Debian 12) when installing under systemd's
  # prefix; under any other prefix <prefix>/lib/..., which systemd also
  # searches for /usr/local and which keeps a test install self-contained.
  foreach(kind UNIT SYSUSERS)
    if(kind STREQUAL "UNIT")
      set(override "${SOFTGRASP_SYSTEMD_UNIT_DIR}")
      set(from_pc "${SOFTGRASP_SYSTEMD_PC_UNIT_DIR}")
      set(fallback "lib/systemd/system")
    else()
      set(override "${SOFTGRASP_SYSUSERS_DIR}")
      set(from_pc "${SOFTGRASP_SYSTEMD_PC_SYSUSERS_DIR}")
      set(fallback "lib/sysusers.d")
    endif()
    if(override)
      _softgrasp_under_prefix(dir "${prefix}" "${override}")
    elseif(from_pc AND prefix STREQUAL "${SOFTGRASP_SYSTEMD_PC_PREFIX}")
      set(dir "${from_pc}")
    else()
      _softgrasp_under_prefix(dir "${prefix}" "${fallback}")
    endif()
    set(${var}_${kind}_DIR "${dir}" PARENT_SCOPE)
  endforeach()

  set(${var}_BIN_DIR "${bin}" PARENT_SCOPE)
  set(${var}_DATA_DIR "${data}" PARENT_SCOPE)
  set(${var}_DOC_DIR "${doc}" PARENT_SCOPE)
  set(${var}_CONFIG_DIR "${config}" PARENT_SCOPE)
endfunction()

# <kind>'s directory of this install (softgrasp_install_dirs), then /<subdir> if any.
function(_softgrasp_destination out kind subdir)
  set(dest "${SOFTGRASP_${kind}_DIR}")
  if(NOT subdir STREQUAL "")
    string(APPEND dest "/${subdir}")
  endif()
  set(${out} "${dest}" PARENT_SCOPE)
endfunction()

# The staging directory for configured copies of one install (prefix and
# DESTDIR): cpack and `cmake --install` may run at once with other prefixes.
function(_softgrasp_staging out)
  string(MD5 key "$ENV{DESTDIR}|${CMAKE_INSTALL_PREFIX}")
  set(${out} "${SOFTGRASP_INSTALL_STAGING}/${key}" PARENT_SCOPE)
endfunction()

# Install time: softgrasp_install_configured(<dir-kind> <subdir> <template>...)
# installs each template (NAME.in → NAME) into <dir-kind>'s directory (BIN,
# DATA, DOC, CONFIG, UNIT, SYSUSERS)/<subdir>, with @SOFTGRASP_BIN_DIR@,
# @SOFTGRASP_DATA_DIR@, @SOFTGRASP_DOC_DIR@ and @SOFTGRASP_CONFIG_DIR@
# replaced by this install's directories.
function(softgrasp_install_configured kind subdir)
  softgrasp_install_dirs("${CMAKE_INSTALL_PREFIX}" SOFTGRASP)
  _softgrasp_staging(staging)
  set(staged "")
  foreach(template IN LISTS ARGN)
    cmake_path(GET template FILENAME name)
    string(REGEX REPLACE "\\.in$" "" name "${name}")
    configure_file("${template}" "${staging}/${kind}/${name}" @ONLY)
    list(APPEND staged "${staging}/${kind}/${name}")
  endforeach()
  _softgrasp_destination(dest ${kind} "${subdir}")
  file(INSTALL DESTINATION "${dest}" TYPE FILE FILES ${staged})
endfunction()

# Install time: softgrasp_install_plain(<dir-kind> <subdir> [RENAME name] <file>...)
# for destinations outside the prefix-relative GNU layout (CONFIG, UNIT,
# SYSUSERS), which a plain install(FILES) cannot resolve per prefix.
function(softgrasp_install_plain kind subdir)
  cmake_parse_arguments(P "" "RENAME" "" ${ARGN})
  softgrasp_install_dirs("${CMAKE_INSTALL_PREFIX}" SOFTGRASP)
  set(rename "")
  if(P_RENAME)
    set(rename RENAME "${P_RENAME}")
  endif()
  _softgrasp_destination(dest ${kind} "${subdir}")
  file(INSTALL DESTINATION "${dest}" TYPE FILE ${rename} FILES ${P_UNPARSED_ARGUMENTS})
endfunction()

# Install time: the example cell configs, into CONFIG/cells. A cell file
# names its scene and DDS config relative to itself (../scenes/X,
# ../dds/Y: right in the source tree); installed, they are rewritten to the
# installed scene (DATA/scenes/X) and DDS config (CONFIG/dds/Y), absolute,
# so the file still works when copied to CONFIG/cell.yaml for the unit. A
# cell whose scene is not under ../scenes/ fails the install rather than
# shipping a broken example.
function(softgrasp_install_cells)
  softgrasp_install_dirs("${CMAKE_INSTALL_PREFIX}" SOFTGRASP)
  _softgrasp_staging(staging)
  set(staged "")
  foreach(cell IN LISTS ARGN)
    file(READ "${cell}" text)
    set(before "${text}")
    string(REGEX REPLACE "(\n|^)scene:([ \t]*)\\.\\./scenes/" "\\1scene:\\2${SOFTGRASP_DATA_DIR}/scenes/" text
                         "${text}")
    if(text STREQUAL before)
      message(FATAL_ERROR "${cell}: no 'scene: ../scenes/...' line to point at the installed scene")
    endif()
    string(REGEX REPLACE "(\n[ \t]+)config_file:([ \t]*)\\.\\./dds/" "\\1config_file:\\2${SOFTGRASP_CONFIG_DIR}/dds/"
                         text "${text}")
    if(text MATCHES "(\n[ \t]+)config_file:[ \t]*\\.")
      message(FATAL_ERROR "${cell}: dds.config_file is relative but not under ../dds/")
    endif()
    cmake_path(GET cell FILENAME name)
    file(WRITE "${staging}/cells/${name}" "${text}")
    list(APPEND staged "${staging}/cells/${name}")
  endforeach()
  file(INSTALL DESTINATION "${SOFTGRASP_CONFIG_DIR}/cells" TYPE FILE FILES ${staged})
endfunction()
