# metrack_lsl (io/lsl): Lab Streaming Layer, protocol 1.10, in metrack's own code (no liblsl
# in Debian 12; decision 0036): stream infos and their XPath queries (pugixml), discovery and
# time sync over UDP, outlets that serve liblsl inlets, a resolver and an inlet that read
# liblsl outlets. May use io/formats and core; io/jobs may use it.
find_package(pugixml REQUIRED)
add_library(metrack_lsl STATIC
  stream_info.cpp
  protocol.cpp
  sample_codec.cpp
  net.cpp
  outlet.cpp
  resolver.cpp
  inlet.cpp
  rigid_body.cpp
  reference_inlet.cpp)
target_include_directories(metrack_lsl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_lsl PUBLIC metrack_formats Threads::Threads PRIVATE pugixml::pugixml)
