// The plugin metrack-portaudio.so (io/device/portaudio_backend.h): the linked
// backend of metrack_portaudio behind one extern "C" entry, for programs that
// load PortAudio only when a command uses an audio interface.
#include "io/device/portaudio_backend.h"
#include "io/plugin_entry.h"

METRACK_DEFINE_PLUGIN_BUILD()

METRACK_PLUGIN_EXPORT const metrack::io::PortAudioBackend* metrack_portaudio_backend_v1() {
  return &metrack::io::linked_portaudio_backend();
}
