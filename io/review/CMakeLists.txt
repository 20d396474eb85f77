# metrack_review_io (io/review): a session's overview for review (envelopes, quality) and its
# annotations file. May use io/session_h5 (and io/formats, core); not the runtime.
add_library(metrack_review_io STATIC
  session_overview.cpp
  annotations.cpp)
target_include_directories(metrack_review_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_review_io PUBLIC metrack_session_h5)
