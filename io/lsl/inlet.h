#pragma once
// Taking an LSL stream in (liblsl's inlet, protocol 1.10): the full info from the data
// port, the streamfeed handshake and test pattern, then samples; time correction
// over the stream's service port (LSL:timedata). Bounded: an info past the bounds
// of stream_info.h, or a stream that breaks its own info (a bad sample tag, a wrong
// test pattern or uid, a string past kMaxStringBytes, a non-finite time stamp),
// throws metrack::Error naming the stream: the caller drops it with that message.
// Memory is bounded too: the inlet reads the socket only when it lacks a whole sample
// (64 KiB at a time), so what waits beyond that stays in the kernel's TCP window, and
// the outlet (liblsl's or metrack's) drops its oldest samples past Max-Buffer-Length.
#include <optional>
#include <string>

#include "io/lsl/net.h"
#include "io/lsl/sample_codec.h"
#include "io/lsl/stream_info.h"

namespace metrack::lsl {

// The fullinfo (with <desc>) of a resolved stream, read from its data port.
StreamInfo fetch_fullinfo(const StreamInfo& resolved, double timeout_s);

struct InletOptions {
  double max_buffer_s = 360.0;  // Max-Buffer-Length asked of the outlet (liblsl's default)
  double timeout_s = 5.0;       // connection and handshake
};

class Inlet {
 public:
  // Connects to `resolved` (v4address, v4data_port from the resolver), reads its
  // fullinfo, sends the streamfeed request and checks the answer and test pattern.
  explicit Inlet(const StreamInfo& resolved, const InletOptions& options = {});

  const StreamInfo& info() const { return info_; }  // the fullinfo
  // The next sample within `timeout_s`, or nullopt. Deduced time stamps are filled in
  // (previous + 1/rate), as liblsl does. Throws metrack::Error when the outlet closed
  // the stream or broke its info.
  std::optional<Sample> pull(double timeout_s);
  // local clock - outlet clock, from the probe with the smallest round trip of 8
  // LSL:timedata probes; add it to the outlet's time stamps. Throws when none answers.
  double time_correction(double timeout_s = 2.0);

 private:
  std::string origin() const;
  StreamInfo info_;
  Fd data_;
  SampleDecoder decoder_;
  double last_time_s_ = 0.0;
};

}  // namespace metrack::lsl
