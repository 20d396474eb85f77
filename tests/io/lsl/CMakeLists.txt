# io/lsl's tests. The format tests need no network (label unit). The interoperability
# tests talk to the real liblsl (node-lsl's prebuilt liblsl64.so, packaging/node-lsl)
# and open discovery sockets: ctest runs each through tests/support/in_private_netns.sh
# (unshare -n, loopback only; it fails, never skips, where no namespace can be made),
# with LSLAPICFG=lsl_api.cfg keeping liblsl's resolver on the machine (label loopback).
# `metrack stream`'s job (io/jobs/lsl_stream.h) is tested here too: it needs liblsl and
# the namespace as the rest.
metrack_add_test(metrack_lsl_format_tests SOURCES lsl_format_test.cpp rigid_body_test.cpp LIBS metrack_lsl)

find_package(pugixml REQUIRED)
set(METRACK_LIBLSL ${PROJECT_SOURCE_DIR}/packaging/node-lsl/node_modules/node-lsl/prebuilt/liblsl64.so)
add_executable(metrack_lsl_liblsl_tests outlet_liblsl_test.cpp inlet_liblsl_test.cpp
               stream_session_liblsl_test.cpp reference_liblsl_test.cpp live_record_liblsl_test.cpp)
target_link_libraries(metrack_lsl_liblsl_tests PRIVATE metrack_io pugixml::pugixml ${CMAKE_DL_LIBS}
                      GTest::gtest GTest::gtest_main)
target_include_directories(metrack_lsl_liblsl_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(metrack_lsl_liblsl_tests PRIVATE METRACK_LIBLSL="${METRACK_LIBLSL}")
# GoogleTest's discovery and ctest's runs both go through the emulator; discovery at
# test time (PRE_TEST), so that a build as a user without namespaces still links.
set_target_properties(metrack_lsl_liblsl_tests PROPERTIES
  CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tests/support/in_private_netns.sh)
gtest_discover_tests(metrack_lsl_liblsl_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
  PROPERTIES LABELS loopback ENVIRONMENT "LSLAPICFG=${CMAKE_CURRENT_SOURCE_DIR}/lsl_api.cfg"
             TIMEOUT 120)
