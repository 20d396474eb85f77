cmake_minimum_required(VERSION 3.22)
# C is required by FindHDF5 (platform notes); the project itself is C++20.
project(metrack VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(METRACK_BUILD_GUI "Build metrack-studio (Qt6)" ON)
option(METRACK_BUILD_TESTS "Build the GoogleTest suites and benchmarks" ON)
# core and its tests alone (no io, apps or GUI): for embedding the DSP elsewhere.
option(METRACK_CORE_ONLY "Build only core/ and its tests" OFF)
# The frame engine's inner loops are vectorized by the compiler; tuning for the
# build machine roughly doubles throughput. Turn off for redistributable packages.
option(METRACK_NATIVE_ARCH "Compile for the build machine's CPU (-march=native)" ON)
# Debian's shared libhdf5 loads libcurl and ~30 libraries behind it (its S3
# driver, which metrack never uses): ~14 ms of every command's start. Its static
# archive brings only what is called (docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md).
option(METRACK_STATIC_HDF5 "Link HDF5's static library (faster start of every program)" ON)

add_compile_options(-Wall -Wextra)
if(METRACK_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positives, both fixed in GCC 13: -Wmaybe-uninitialized inside
  # avx512fintrin.h when Eigen vectorizes for AVX-512 (GCC PR 105593), and
  # -Wrestrict inside std::string's operator+ at -O3 (GCC PR 105329).
  add_compile_options(-Wno-maybe-uninitialized -Wno-restrict)
endif()

# core needs Eigen and FFTW only; everything else is for io/, the programs and
# the GUI (their own CMakeLists find HDF5, PortAudio, OpenSSL, Qt).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
if(NOT METRACK_CORE_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 REQUIRED)
  pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
endif()

add_subdirectory(core)
if(NOT METRACK_CORE_ONLY)
  # metrack_add_plugin(): the libraries the command line loads on first use.
  include(cmake/metrack_plugins.cmake)
  # Read by FindHDF5 (io/session_h5/CMakeLists.txt).
  set(HDF5_USE_STATIC_LIBRARIES ${METRACK_STATIC_HDF5})
  add_subdirectory(io)
  add_subdirectory(app)
  if(METRACK_BUILD_GUI)
    add_subdirectory(ui)
  endif()
  # Installed files beside the programs, and the Debian package (cpack;
  # packaging/make-deb.sh).
  add_subdirectory(packaging)
  include(cmake/metrack_cpack.cmake)
endif()

if(METRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
