# The LSL outlet's producer side (io/lsl/outlet.h): what Outlet::push costs the thread
# that pushes, with no consumer and with one that never reads. It opens sockets: run it
# in a private network namespace, tests/support/in_private_netns.sh build/tests/bench/bench_lsl_outlet
if(TARGET metrack_lsl)
  add_executable(bench_lsl_outlet lsl_outlet_bench.cpp)
  target_link_libraries(bench_lsl_outlet PRIVATE metrack_lsl benchmark::benchmark)
  target_compile_options(bench_lsl_outlet PRIVATE -O3)
endif()
