# The Debian package (CPack's DEB generator): packaging/make-deb.sh configures a
# portable Release build (METRACK_NATIVE_ARCH=OFF) and runs cpack. What goes in
# is what `install()` names: app/ (the programs) and packaging/CMakeLists.txt
# (man pages, completion, desktop entry, metainfo, icon, examples, docs).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME metrack)
set(CPACK_PACKAGE_VENDOR "metrack developers")
set(CPACK_PACKAGE_CONTACT "metrack developers <dev@metrack.invalid>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "magnetoelectric motion tracking: live GUI and command line")
set(CPACK_PACKAGE_DESCRIPTION
  "metrack operates a magnetoelectric (ME) motion-tracking rig: triaxial coil
actuators worn on the body, triaxial ME sensor arrays around a treadmill and a
multichannel audio interface. It demodulates every sensor element and turns
the field of every actuator-sensor pair into a distance and, with
characterized sensors, a relative pose. A physics-based simulated rig lets
every step run without hardware.

metrack-studio is the live GUI (distances, spectra, characterization,
calibration, review, clinician report); metrack is the command line
(simulate, process, characterize, calibrate, record, gait, exports).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# 0755 directories whatever the builder's umask (lintian: non-standard-dir-perm).
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
  OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # metrack_0.2.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/metrack/metrack")
# Depends from the programs' shared libraries (dpkg-shlibdeps, package dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The simulated rig needs no audio server; a real one is reached through
# PortAudio's ALSA or PulseAudio back ends. The study workflow
# (/usr/share/metrack/examples/study) runs with snakemake, its SLURM status
# script with python3.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "pulseaudio, snakemake, python3")
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)

include(CPack)
