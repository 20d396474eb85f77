# What `cmake --install` (and so the Debian package, cmake/metrack_cpack.cmake)
# puts beside the programs (their install() rules are in app/CMakeLists.txt):
# man pages and the bash completion generated from the programs' own --help
# after they are built (so they stay in sync), the desktop entry, AppStream
# metainfo, icon, the example rig and recording, the study workflow, docs,
# copyright and changelog.
include(GNUInstallDirs)

set(METRACK_APP_ID io.github.metrack.Studio)
set(gen ${CMAKE_CURRENT_BINARY_DIR})
# Every custom command below makes the folders of its outputs first: Ninja
# creates them itself, Unix Makefiles does not (and a command that relies on
# another one's folder races with it under make -j).

# --- bash completion and the subcommand part of metrack(1) -----------------
# packaging/cli-docs.sh runs `metrack --help` and each subcommand's --help:
# the completion knows every subcommand and option there is.
add_custom_command(
  OUTPUT ${gen}/completion/metrack ${gen}/man/metrack.h2m
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/completion ${gen}/man
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli-docs.sh $<TARGET_FILE:metrack>
          ${gen}/completion/metrack ${gen}/man/metrack.h2m
  DEPENDS metrack ${CMAKE_CURRENT_SOURCE_DIR}/cli-docs.sh
  COMMENT "bash completion and man page sections from metrack --help"
  VERBATIM)
set(doc_outputs ${gen}/completion/metrack)
install(FILES ${gen}/completion/metrack
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)

# --- man pages (help2man) ----------------------------------------------------
# Optional for a developer build (skipped without help2man); make-deb.sh
# requires them.
find_program(METRACK_HELP2MAN help2man)
find_program(METRACK_GZIP gzip REQUIRED)
if(METRACK_HELP2MAN)
  add_custom_command(
    OUTPUT ${gen}/man/metrack.1.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/man
    COMMAND ${METRACK_HELP2MAN} --no-info --section=1
            "--name=magnetoelectric distance tracking (command line)"
            --include=${gen}/man/metrack.h2m
            --include=${CMAKE_CURRENT_SOURCE_DIR}/man/metrack.h2m
            --output=${gen}/man/metrack.1 $<TARGET_FILE:metrack>
    COMMAND ${METRACK_GZIP} -9nf ${gen}/man/metrack.1
    DEPENDS metrack ${gen}/man/metrack.h2m ${CMAKE_CURRENT_SOURCE_DIR}/man/metrack.h2m
    COMMENT "man page metrack.1 (help2man)"
    VERBATIM)
  list(APPEND doc_outputs ${gen}/man/metrack.1.gz)
  install(FILES ${gen}/man/metrack.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  if(METRACK_BUILD_GUI)
    # metrack-studio answers --help and --version without a display.
    add_custom_command(
      OUTPUT ${gen}/man/metrack-studio.1.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/man
      COMMAND ${METRACK_HELP2MAN} --no-info --section=1
              "--name=operate a magnetoelectric motion-tracking rig (GUI)"
              --include=${CMAKE_CURRENT_SOURCE_DIR}/man/metrack-studio.h2m
              --output=${gen}/man/metrack-studio.1 $<TARGET_FILE:metrack-studio>
      COMMAND ${METRACK_GZIP} -9nf ${gen}/man/metrack-studio.1
      DEPENDS metrack-studio ${CMAKE_CURRENT_SOURCE_DIR}/man/metrack-studio.h2m
      COMMENT "man page metrack-studio.1 (help2man)"
      VERBATIM)
    list(APPEND doc_outputs ${gen}/man/metrack-studio.1.gz)
    install(FILES ${gen}/man/metrack-studio.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  endif()
else()
  message(STATUS "help2man not found: no man pages (packaging/install-deps.sh installs help2man)")
endif()

# --- example rig and recording -------------------------------------------------
# The repository holds no example files: `metrack simulate` writes them here at
# build time (2 s of treadmill gait, seed 1: rig.json, raw.wav, reference.tsv).
set(example ${gen}/example-gait)
add_custom_command(
  OUTPUT ${example}/rig.json ${example}/raw.wav ${example}/reference.tsv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${example}
  COMMAND $<TARGET_FILE:metrack> simulate --scenario gait --speed 1.0 --duration 2 --seed 1
          --out ${example} --force
  DEPENDS metrack
  COMMENT "example recording (metrack simulate)"
  VERBATIM)
list(APPEND doc_outputs ${example}/rig.json)
install(FILES ${example}/rig.json ${example}/raw.wav ${example}/reference.tsv
              ${CMAKE_CURRENT_SOURCE_DIR}/examples/README
        DESTINATION ${CMAKE_INSTALL_DATADIR}/metrack/examples/gait)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/study
        DESTINATION ${CMAKE_INSTALL_DATADIR}/metrack/examples USE_SOURCE_PERMISSIONS)

# --- desktop entry, metainfo, icon (the studio) -------------------------------
if(METRACK_BUILD_GUI)
  install(FILES desktop/${METRACK_APP_ID}.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES desktop/${METRACK_APP_ID}.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
  install(FILES desktop/${METRACK_APP_ID}.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
endif()

# --- /usr/share/doc/metrack -----------------------------------------------------
# changelog.gz: the package's Debian changelog (lintian wants one in a native
# package); CHANGELOG.md is the project's own. Dated SOURCE_DATE_EPOCH when set.
string(TIMESTAMP METRACK_DEB_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
set(METRACK_DEB_VERSION ${PROJECT_VERSION})
set(METRACK_DEB_MAINTAINER "metrack developers <dev@metrack.invalid>")
configure_file(debian/changelog.in ${gen}/doc/changelog @ONLY)
set(docs_gz ${gen}/doc/gz/changelog.gz ${gen}/doc/gz/CHANGELOG.md.gz ${gen}/doc/gz/README.md.gz)
add_custom_command(
  OUTPUT ${docs_gz}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/doc/gz
  COMMAND ${CMAKE_COMMAND} -E copy ${gen}/doc/changelog ${PROJECT_SOURCE_DIR}/CHANGELOG.md
          ${PROJECT_SOURCE_DIR}/README.md ${gen}/doc/gz/
  COMMAND ${METRACK_GZIP} -9nf ${gen}/doc/gz/changelog ${gen}/doc/gz/CHANGELOG.md
          ${gen}/doc/gz/README.md
  DEPENDS ${gen}/doc/changelog ${PROJECT_SOURCE_DIR}/CHANGELOG.md ${PROJECT_SOURCE_DIR}/README.md
  VERBATIM)
# Its own target: needs no program, so Packaging.MakefilesDocs
# (tests/CMakeLists.txt) builds it alone with Unix Makefiles.
add_custom_target(metrack_doc_gz DEPENDS ${docs_gz})
install(FILES debian/copyright ${docs_gz} DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The user documentation: file formats, sessions, a real rig.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

add_custom_target(metrack_install_files ALL DEPENDS ${doc_outputs})
add_dependencies(metrack_install_files metrack_doc_gz)
