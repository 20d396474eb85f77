# io/export tests: the CSV export read back against the session, the
# clinician report's numbers against the gait CSV and the simulator, the
# Motion-BIDS export checked by the real BIDS validator (packaging/bids-validator,
# installed by packaging/install-deps.sh; the test fails when it is missing).
find_program(METRACK_NODE node)
metrack_add_test(metrack_export_tests
  SOURCES csv_export_test.cpp bids_export_test.cpp clinician_report_test.cpp
  LIBS metrack_io)
target_compile_definitions(metrack_export_tests PRIVATE
  METRACK_NODE="${METRACK_NODE}"
  METRACK_BIDS_VALIDATOR="${PROJECT_SOURCE_DIR}/packaging/bids-validator/node_modules/bids-validator/bin/bids-validator")
