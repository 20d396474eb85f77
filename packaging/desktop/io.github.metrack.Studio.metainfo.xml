<?xml version="1.0" encoding="UTF-8"?>
<!-- AppStream metainfo of metrack (packaging/CMakeLists.txt installs it to
     /usr/share/metainfo). The screenshots are the PNGs in resources/screenshots,
     addressed on GitHub's main branch because AppStream wants URLs. -->
<component type="desktop-application">
  <id>io.github.metrack.Studio</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>MIT AND GPL-3.0-or-later</project_license>
  <name>metrack studio</name>
  <summary>Track body motion with magnetoelectric sensors</summary>
  <developer_name>metrack developers</developer_name>
  <description>
    <p>
      Magnetoelectric (ME) motion tracking: metrack operates a rig of triaxial coil
      actuators worn on the body, triaxial ME sensor arrays worn and fixed around a
      treadmill, and a multichannel audio interface in between. It drives the coils with carriers near
      7.5 kHz, equalizes every resonant sensor element, demodulates with matched filters
      and turns the field of every actuator-sensor pair into a distance and, with
      characterized sensors, a full relative pose.
    </p>
    <p>
      It runs out of the box on a physics-based simulated rig, so every step can be tried
      without hardware. The package holds:
    </p>
    <ul>
      <li>metrack-studio: live distances, spectra, coil currents and channel health; sensor
        characterization; the calibration wizard; reviewing sessions and a clinician report</li>
      <li>metrack: the command line for simulating, processing, characterizing, calibrating,
        recording, gait analysis and exports (CSV, Motion-BIDS, PDF report)</li>
    </ul>
  </description>
  <launchable type="desktop-id">io.github.metrack.Studio.desktop</launchable>
  <icon type="stock">io.github.metrack.Studio</icon>
  <url type="homepage">https://github.com/metrack/metrack</url>
  <url type="bugtracker">https://github.com/metrack/metrack/issues</url>
  <categories>
    <category>Science</category>
    <category>Physics</category>
  </categories>
  <keywords>
    <keyword>magnetoelectric</keyword>
    <keyword>motion tracking</keyword>
    <keyword>gait</keyword>
  </keywords>
  <provides>
    <binary>metrack</binary>
    <binary>metrack-studio</binary>
  </provides>
  <screenshots>
    <screenshot type="default">
      <caption>The Live workspace on the simulated rig</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/shell-live.png</image>
    </screenshot>
    <screenshot>
      <caption>Every live view at once</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/all-views.png</image>
    </screenshot>
    <screenshot>
      <caption>Characterizing a sensor element</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/characterize-fit.png</image>
    </screenshot>
    <screenshot>
      <caption>Training the spatial calibration</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/calibrate-4-train.png</image>
    </screenshot>
    <screenshot>
      <caption>Reviewing a session</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/review.png</image>
    </screenshot>
    <screenshot>
      <caption>The clinician report</caption>
      <image>https://github.com/metrack/metrack/raw/main/resources/screenshots/report-preview.png</image>
    </screenshot>
  </screenshots>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.2.0" date="2026-12-16"/>
  </releases>
</component>
