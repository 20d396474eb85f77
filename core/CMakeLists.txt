# core: physics and DSP. No Qt, no file I/O, no threads (docs/dev/architecture.md#layers).
add_library(metrack_core STATIC
  rig.cpp
  plausible_range.cpp
  dsp/biquad.cpp
  dsp/peak_filter.cpp
  dsp/sensor_model.cpp
  dsp/resonator.cpp
  dsp/matched_filter_bank.cpp
  dsp/welch.cpp
  field.cpp
  distance.cpp
  pose.cpp
  phase_estimator.cpp
  pipeline.cpp
  stream_processor.cpp
  reference.cpp
  live/spectrum_monitor.cpp
  live/coil_monitor.cpp
  live/channel_health.cpp
  review/envelope_pyramid.cpp
  review/range_statistics.cpp
  estimator/field_smoother.cpp
  estimator/live_precise.cpp
  estimator/spectral_wiener.cpp
  estimator/pose_fit.cpp
  estimator/pose_smoother.cpp
  pose_bound.cpp
  sim/random.cpp
  sim/motion.cpp
  sim/hardware.cpp
  sim/simulator.cpp
)
target_include_directories(metrack_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_core PUBLIC Eigen3::Eigen PkgConfig::FFTW)
# The matched-filter sums are reductions: let the compiler reassociate only the
# loops marked `omp simd` (no OpenMP runtime is linked).
target_compile_options(metrack_core PRIVATE -O3 -fopenmp-simd)

# Feature folders add their sources to metrack_core.
foreach(sub characterization calibration gait wiring)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
