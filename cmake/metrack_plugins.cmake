# Plugins: MODULE libraries that the command line loads on first use
# (io/plugin_library.h; docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md),
# so that a command that needs neither never loads Qt or PortAudio.
#
#   metrack_add_plugin(<name> SOURCES <entry.cpp> LIBS <static libraries>)
#
# builds <name>.so beside the programs (build/app, where io/plugin_library.h
# looks first) and installs it into ${METRACK_PLUGIN_INSTALL_DIR}, which the
# programs find relative to their own folder (METRACK_PLUGIN_RELATIVE_DIR).
# Every static library the plugin links, and what they link, is compiled
# position-independent (-fPIC; -fno-semantic-interposition keeps the
# inlining of -fPIE). Only the entry's extern "C" functions are exported
# (hidden visibility, --exclude-libs), a missing symbol fails the link
# (--no-undefined), and only the shared libraries used are NEEDED (--as-needed).
include(GNUInstallDirs)
set(METRACK_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/metrack)
file(RELATIVE_PATH METRACK_PLUGIN_RELATIVE_DIR
     /${CMAKE_INSTALL_BINDIR} /${METRACK_PLUGIN_INSTALL_DIR})
set(METRACK_PROGRAM_OUTPUT_DIR ${PROJECT_BINARY_DIR}/app)

function(metrack_position_independent target)
  get_target_property(type ${target} TYPE)
  get_target_property(imported ${target} IMPORTED)
  if(imported OR NOT type STREQUAL "STATIC_LIBRARY")
    return()
  endif()
  get_target_property(done ${target} POSITION_INDEPENDENT_CODE)
  if(done)
    return()
  endif()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  get_target_property(deps ${target} LINK_LIBRARIES)
  foreach(dep IN LISTS deps)
    if(TARGET ${dep})
      metrack_position_independent(${dep})
    endif()
  endforeach()
endfunction()

function(metrack_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${P_SOURCES})
  target_link_libraries(${name} PRIVATE ${P_LIBS})
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${METRACK_PROGRAM_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${name} PRIVATE LINKER:--exclude-libs,ALL LINKER:--as-needed LINKER:-O1)
  # A sanitizer's runtime is the program's: its symbols are undefined in a
  # plugin until it is loaded (the asan and tsan presets).
  if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    target_link_options(${name} PRIVATE LINKER:--no-undefined)
  endif()
  foreach(lib IN LISTS P_LIBS)
    metrack_position_independent(${lib})
  endforeach()
  install(TARGETS ${name} LIBRARY DESTINATION ${METRACK_PLUGIN_INSTALL_DIR})
  set_property(GLOBAL APPEND PROPERTY METRACK_PLUGINS ${name})
endfunction()
