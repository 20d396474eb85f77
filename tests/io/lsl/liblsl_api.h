#pragma once
// The real liblsl as the peer of metrack's LSL code in the interoperability tests:
// node-lsl's prebuilt liblsl64.so (liblsl 1.12, protocol 110; packaging/node-lsl),
// loaded with dlopen(). The few C functions used are declared here as liblsl's
// include/lsl/*.h declares them (the types are opaque pointers).
#include <dlfcn.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace metrack::lsl::test {

using lsl_streaminfo = void*;
using lsl_inlet = void*;
using lsl_outlet = void*;
using lsl_xml_ptr = void*;
constexpr int cft_float32 = 1;
constexpr int cft_string = 3;

struct LibLsl {
  int32_t (*protocol_version)();
  double (*local_clock)();
  int32_t (*resolve_byprop)(lsl_streaminfo* buffer, uint32_t elements, const char* prop, const char* value,
                            int32_t minimum, double timeout);
  int32_t (*resolve_all)(lsl_streaminfo* buffer, uint32_t elements, double wait_time);
  lsl_streaminfo (*create_streaminfo)(const char* name, const char* type, int32_t channels, double srate,
                                      int32_t format, const char* source_id);
  void (*destroy_streaminfo)(lsl_streaminfo info);
  const char* (*get_name)(lsl_streaminfo info);
  const char* (*get_type)(lsl_streaminfo info);
  const char* (*get_source_id)(lsl_streaminfo info);
  const char* (*get_hostname)(lsl_streaminfo info);
  int32_t (*get_channel_count)(lsl_streaminfo info);
  double (*get_nominal_srate)(lsl_streaminfo info);
  char* (*get_xml)(lsl_streaminfo info);
  void (*destroy_string)(char* s);
  lsl_inlet (*create_inlet)(lsl_streaminfo info, int32_t max_buflen, int32_t max_chunklen, int32_t recover);
  void (*destroy_inlet)(lsl_inlet in);
  lsl_streaminfo (*get_fullinfo)(lsl_inlet in, double timeout, int32_t* ec);
  void (*open_stream)(lsl_inlet in, double timeout, int32_t* ec);
  double (*time_correction)(lsl_inlet in, double timeout, int32_t* ec);
  double (*pull_sample_f)(lsl_inlet in, float* buffer, int32_t elements, double timeout, int32_t* ec);
  double (*pull_sample_str)(lsl_inlet in, char** buffer, int32_t elements, double timeout, int32_t* ec);
  lsl_outlet (*create_outlet)(lsl_streaminfo info, int32_t chunk_size, int32_t max_buffered);
  void (*destroy_outlet)(lsl_outlet out);
  int32_t (*push_sample_ftp)(lsl_outlet out, const float* data, double timestamp, int32_t pushthrough);
  int32_t (*push_sample_strtp)(lsl_outlet out, const char** data, double timestamp, int32_t pushthrough);
  int32_t (*wait_for_consumers)(lsl_outlet out, double timeout);
  // A stream info's <desc> (the rigid-body outlets of reference_liblsl_test.cpp).
  lsl_xml_ptr (*get_desc)(lsl_streaminfo info);
  lsl_xml_ptr (*append_child)(lsl_xml_ptr e, const char* name);
  lsl_xml_ptr (*append_child_value)(lsl_xml_ptr e, const char* name, const char* value);

  // Loads METRACK_LIBLSL (the path CMake gives); throws naming what is missing, so a
  // test without liblsl fails rather than skips.
  static const LibLsl& get() {
    static const LibLsl lib = load();
    return lib;
  }

 private:
  static LibLsl load() {
    void* h = dlopen(METRACK_LIBLSL, RTLD_NOW | RTLD_LOCAL);
    if (!h)
      throw std::runtime_error(std::string("cannot load liblsl (") + dlerror() +
                               "); install it with packaging/install-deps.sh (npm ci in packaging/node-lsl)");
    LibLsl l{};
    auto sym = [h](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(h, name));
      if (!fn) throw std::runtime_error(std::string("liblsl has no ") + name);
    };
    sym(l.protocol_version, "lsl_protocol_version");
    sym(l.local_clock, "lsl_local_clock");
    sym(l.resolve_byprop, "lsl_resolve_byprop");
    sym(l.resolve_all, "lsl_resolve_all");
    sym(l.create_streaminfo, "lsl_create_streaminfo");
    sym(l.destroy_streaminfo, "lsl_destroy_streaminfo");
    sym(l.get_name, "lsl_get_name");
    sym(l.get_type, "lsl_get_type");
    sym(l.get_source_id, "lsl_get_source_id");
    sym(l.get_hostname, "lsl_get_hostname");
    sym(l.get_channel_count, "lsl_get_channel_count");
    sym(l.get_nominal_srate, "lsl_get_nominal_srate");
    sym(l.get_xml, "lsl_get_xml");
    sym(l.destroy_string, "lsl_destroy_string");
    sym(l.create_inlet, "lsl_create_inlet");
    sym(l.destroy_inlet, "lsl_destroy_inlet");
    sym(l.get_fullinfo, "lsl_get_fullinfo");
    sym(l.open_stream, "lsl_open_stream");
    sym(l.time_correction, "lsl_time_correction");
    sym(l.pull_sample_f, "lsl_pull_sample_f");
    sym(l.pull_sample_str, "lsl_pull_sample_str");
    sym(l.create_outlet, "lsl_create_outlet");
    sym(l.destroy_outlet, "lsl_destroy_outlet");
    sym(l.push_sample_ftp, "lsl_push_sample_ftp");
    sym(l.push_sample_strtp, "lsl_push_sample_strtp");
    sym(l.wait_for_consumers, "lsl_wait_for_consumers");
    sym(l.get_desc, "lsl_get_desc");
    sym(l.append_child, "lsl_append_child");
    sym(l.append_child_value, "lsl_append_child_value");
    return l;
  }
};

}  // namespace metrack::lsl::test
