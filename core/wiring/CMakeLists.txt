target_sources(metrack_core PRIVATE
  tone_level.cpp
  wiring_check.cpp
)
