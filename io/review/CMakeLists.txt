# metrack_review_io (io/review): a session's overview for review (envelopes, quality) and its
# annotations and stride event edits (sidecars beside it). May use io/session_h5 (and io/formats, core); not the runtime.
add_library(metrack_review_io STATIC
  session_overview.cpp
  annotations.cpp
  sidecar_envelope.cpp
  sidecar_lock.cpp
  stride_edits.cpp)
target_include_directories(metrack_review_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_review_io PUBLIC metrack_session_h5)
