# The LSL outlet's producer side (io/lsl/outlet.h): what Outlet::push costs the thread
# that pushes, with no consumer and with one that never reads. It opens sockets: run it
# in a private network namespace, tests/support/in_private_netns.sh build/tests/bench/bench_lsl_outlet
if(TARGET metrack_lsl)
  add_executable(bench_lsl_outlet lsl_outlet_bench.cpp)
  target_link_libraries(bench_lsl_outlet PRIVATE metrack_lsl benchmark::benchmark)
  target_compile_options(bench_lsl_outlet PRIVATE -O3)
endif()

# What a consumer sees (docs/results/lsl.md): push -> liblsl inlet receipt, frame end ->
# receipt through the live path, and CPU per second of streaming; against node-lsl's
# liblsl (dlopen). In a private network namespace, with tests/io/lsl/lsl_api.cfg:
#   LSLAPICFG=tests/io/lsl/lsl_api.cfg tests/support/in_private_netns.sh build/tests/bench/bench_lsl_latency
if(TARGET metrack_io)
  add_executable(bench_lsl_latency lsl_latency_bench.cpp)
  target_link_libraries(bench_lsl_latency PRIVATE metrack_io benchmark::benchmark ${CMAKE_DL_LIBS})
  target_include_directories(bench_lsl_latency PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_lsl_latency PRIVATE
    METRACK_LIBLSL="${PROJECT_SOURCE_DIR}/packaging/node-lsl/node_modules/node-lsl/prebuilt/liblsl64.so")
endif()
