#include "io/lsl/inlet.h"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "io/lsl/clock.h"
#include "io/lsl/protocol.h"

namespace metrack::lsl {
namespace {

std::string peer_of(const StreamInfo& s) { return s.v4address + ":" + std::to_string(s.v4data_port); }

void send_all(int fd, const std::string& bytes, const std::string& what) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    pollfd p{fd, POLLOUT, 0};
    if (poll(&p, 1, 5000) != 1) throw Error(what + ": cannot send the request");
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno != EAGAIN) throw Error(what + ": " + std::strerror(errno));
    if (n > 0) sent += static_cast<std::size_t>(n);
  }
}

// Reads what arrives within the time left until `deadline_s`; 0 bytes: closed.
// Returns -1 on timeout.
long read_some(int fd, std::string& into, double deadline_s, const std::string& what) {
  const double left = deadline_s - local_clock_s();
  pollfd p{fd, POLLIN, 0};
  if (left <= 0 || poll(&p, 1, std::max(1, static_cast<int>(left * 1000))) != 1) return -1;
  char buffer[65536];
  const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return -1;
    throw Error(what + ": " + std::strerror(errno));
  }
  into.append(buffer, static_cast<std::size_t>(n));
  return n;
}

}  // namespace

StreamInfo fetch_fullinfo(const StreamInfo& resolved, double timeout_s) {
  const std::string origin = "LSL stream '" + resolved.name + "' at " + peer_of(resolved);
  const Fd fd = tcp_connect(resolved.v4address, resolved.v4data_port, timeout_s);
  send_all(fd.get(), "LSL:fullinfo\r\n", origin);
  std::string xml;
  const double deadline = local_clock_s() + timeout_s;
  for (;;) {
    const long n = read_some(fd.get(), xml, deadline, origin);
    if (n == 0) break;
    if (n < 0) throw Error(origin + ": no full info within " + std::to_string(timeout_s) + " s");
    if (xml.size() > kMaxInfoBytes) throw Error(origin + ": full info longer than 1 MiB");
  }
  StreamInfo info = parse_stream_info(xml, origin);
  if (info.uid != resolved.uid) throw Error(origin + ": full info has another uid than the resolved stream");
  info.v4address = resolved.v4address;
  return info;
}

Inlet::Inlet(const StreamInfo& resolved, const InletOptions& options)
    : info_(fetch_fullinfo(resolved, options.timeout_s)),
      decoder_(info_.format, info_.channel_count, "LSL stream '" + resolved.name + "' at " + peer_of(resolved)) {
  data_ = tcp_connect(info_.v4address, info_.v4data_port, options.timeout_s);
  FeedRequest request;
  request.protocol_version = kProtocolVersion;
  request.uid = info_.uid;
  request.value_size = info_.format == ChannelFormat::kFloat32 ? 4 : -1;  // protocol.h: FeedRequest
  const double rate = info_.nominal_srate_hz > 0 ? info_.nominal_srate_hz : 100.0;
  request.max_buffer_length = static_cast<int>(std::min(1e9, std::max(1.0, std::ceil(options.max_buffer_s * rate))));
  request.max_chunk_length = 0;
  send_all(data_.get(), format_feed_request(request, info_), origin());

  std::string bytes;
  const double deadline = local_clock_s() + options.timeout_s;
  std::optional<std::size_t> end;
  while (!(end = head_end(bytes))) {
    const long n = read_some(data_.get(), bytes, deadline, origin());
    if (n == 0) {
      // A refusal ("LSL/110 404 Not found") is a head of one line before the close.
      std::string status;
      try {
        if (!bytes.empty()) status = " (status " + std::to_string(parse_feed_response(bytes + "\r\n").status) + ")";
      } catch (const Error&) {
        status = " (with a malformed answer)";
      }
      throw Error(origin() + ": the outlet closed the connection during the handshake" + status);
    }
    if (n < 0) throw Error(origin() + ": no streamfeed answer within " + std::to_string(options.timeout_s) + " s");
  }
  const FeedResponse response = parse_feed_response(std::string_view(bytes).substr(0, *end));
  if (response.status != 200)
    throw Error(origin() + ": the outlet answered status " + std::to_string(response.status));
  if (response.uid != info_.uid) throw Error(origin() + ": the streamfeed answer has another uid");
  if (response.byte_order != 1234 && response.byte_order != 0)
    throw Error(origin() + ": byte order " + std::to_string(response.byte_order) + " (metrack reads 1234)");
  if (response.data_protocol_version < 110)
    throw Error(origin() + ": data protocol " + std::to_string(response.data_protocol_version) + " (metrack reads 110)");
  decoder_.feed(std::string_view(bytes).substr(*end));
  for (int offset : {4, 2}) {
    std::optional<Sample> s;
    while (!(s = decoder_.next())) {
      std::string more;
      const long n = read_some(data_.get(), more, deadline, origin());
      if (n <= 0) throw Error(origin() + ": no test pattern after the handshake");
      decoder_.feed(more);
    }
    if (!is_test_pattern(*s, info_, offset))
      throw Error(origin() + ": the test-pattern sample (offset " + std::to_string(offset) +
                  ") does not match LSL 1.10's");
  }
}

std::string Inlet::origin() const { return "LSL stream '" + info_.name + "' at " + peer_of(info_); }

std::optional<Sample> Inlet::pull(double timeout_s) {
  const double deadline = local_clock_s() + timeout_s;
  for (;;) {
    if (std::optional<Sample> s = decoder_.next()) {
      if (!s->time_s) {
        s->time_s = last_time_s_ + (info_.nominal_srate_hz > 0 ? 1.0 / info_.nominal_srate_hz : 0.0);
      } else if (!std::isfinite(*s->time_s)) {
        throw Error(origin() + ": a sample with a non-finite time stamp");
      }
      last_time_s_ = *s->time_s;
      return s;
    }
    std::string more;
    const long n = read_some(data_.get(), more, deadline, origin());
    if (n == 0) throw Error(origin() + ": the outlet closed the stream");
    if (n < 0) return std::nullopt;
    decoder_.feed(more);
  }
}

double Inlet::time_correction(double timeout_s) {
  const Fd fd = udp_socket(info_.v4address == "127.0.0.1" ? "127.0.0.1" : "0.0.0.0", 0);
  const sockaddr_in to = ipv4(info_.v4address, info_.v4service_port);
  const int wave = static_cast<int>(static_cast<long long>(local_clock_s() * 1000) % 1000000);
  double best_rtt = std::numeric_limits<double>::infinity(), best_offset = 0.0;
  const double deadline = local_clock_s() + timeout_s;
  int sent = 0;
  double next_probe = 0.0;
  char buffer[1024];
  while (local_clock_s() < deadline && (sent < 8 || !std::isfinite(best_rtt))) {
    if (sent < 8 && local_clock_s() >= next_probe) {
      const std::string probe = format_timedata_request({wave, local_clock_s()});
      (void)sendto(fd.get(), probe.data(), probe.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
      ++sent;
      next_probe = local_clock_s() + 0.01;
    }
    pollfd p{fd.get(), POLLIN, 0};
    if (poll(&p, 1, 10) != 1) continue;
    const ssize_t n = recv(fd.get(), buffer, sizeof buffer, 0);
    const double t3 = local_clock_s();
    if (n <= 0) continue;
    try {
      const TimedataReply r = parse_timedata_reply(std::string_view(buffer, static_cast<std::size_t>(n)));
      if (r.wave_id != wave) continue;
      const double rtt = (t3 - r.t0_s) - (r.t2_s - r.t1_s);
      const double offset = ((r.t1_s - r.t0_s) + (r.t2_s - t3)) / 2;  // outlet clock - ours
      if (rtt >= 0 && rtt < best_rtt) {
        best_rtt = rtt;
        best_offset = offset;
      }
    } catch (const Error&) {
      // A malformed reply is no estimate; the others still count.
    }
    if (sent >= 8 && std::isfinite(best_rtt) && local_clock_s() > next_probe) break;
  }
  if (!std::isfinite(best_rtt)) throw Error(origin() + ": no answer to LSL:timedata within " + std::to_string(timeout_s) + " s");
  return -best_offset;
}

}  // namespace metrack::lsl
