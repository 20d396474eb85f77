# metrack_engine (io/engine): the one frame-by-frame engine that live acquisition, replay and
# the CLI share: its capture and processing threads, the SPSC hand-over and the record target
# interface (docs/dev/architecture.md#threads). May use io/device (and so io/formats, core).
add_library(metrack_engine STATIC engine.cpp)
target_include_directories(metrack_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_engine PUBLIC metrack_devices Threads::Threads)
