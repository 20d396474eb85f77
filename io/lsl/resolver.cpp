#include "io/lsl/resolver.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/error.h"
#include "io/lsl/clock.h"
#include "io/lsl/protocol.h"

namespace metrack::lsl {
namespace {
constexpr double kWaveInterval_s = 0.5;  // liblsl's MulticastMinRTT
}

std::string query_for(const std::string& prop, const std::string& value) {
  if (value.find('\'') != std::string::npos || prop.find_first_of("'\"[]()=") != std::string::npos)
    throw Error("LSL query: '" + prop + "=" + value + "' may not contain quotes or brackets");
  std::string q = "session_id='default'";
  if (!prop.empty()) q += " and " + prop + "='" + value + "'";
  return q;
}

Resolved resolve(const std::string& query, const NetworkOptions& network, double timeout_s, int minimum) {
  const std::string bind_address =
      !network.listen_address.empty() ? network.listen_address
                                      : (network.scope == Scope::kMachine ? "127.0.0.1" : "0.0.0.0");
  const Fd fd = udp_socket(bind_address, 0);
  if (network.scope != Scope::kMachine) {
    const int one = 1;
    setsockopt(fd.get(), SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
    const unsigned char ttl = static_cast<unsigned char>(multicast_ttl(network.scope));
    setsockopt(fd.get(), IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    if (!network.listen_address.empty()) {
      const in_addr iface = ipv4(network.listen_address, 0).sin_addr;
      setsockopt(fd.get(), IPPROTO_IP, IP_MULTICAST_IF, &iface, sizeof iface);
    }
  }
  ShortinfoRequest request{query, local_port(fd.get()), std::to_string(std::hash<std::string>()(query))};
  const std::string message = format_shortinfo_request(request);
  std::vector<sockaddr_in> targets;
  for (const std::string& a : discovery_addresses(network.scope)) targets.push_back(ipv4(a, kMulticastPort));

  Resolved out;
  const double start = local_clock_s();
  double next_wave = start;
  char buffer[65536];
  for (;;) {
    const double now = local_clock_s();
    if (now - start >= timeout_s) break;
    if (minimum > 0 && static_cast<int>(out.streams.size()) >= minimum) break;
    if (now >= next_wave) {
      for (const sockaddr_in& t : targets)
        (void)sendto(fd.get(), message.data(), message.size(), MSG_DONTWAIT,
                     reinterpret_cast<const sockaddr*>(&t), sizeof t);
      next_wave = now + kWaveInterval_s;
    }
    const double wait_s = std::min(next_wave, start + timeout_s) - local_clock_s();
    pollfd p{fd.get(), POLLIN, 0};
    if (poll(&p, 1, std::max(1, static_cast<int>(std::ceil(wait_s * 1000)))) != 1) continue;
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = recvfrom(fd.get(), buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n <= 0) continue;
    const std::string origin = "LSL reply from " + address_text(from);
    try {
      const ShortinfoReply reply = split_shortinfo_reply(std::string_view(buffer, static_cast<std::size_t>(n)));
      if (reply.query_id != request.query_id) continue;  // an answer to another query
      StreamInfo info = parse_stream_info(reply.xml, origin);
      info.v4address = address_text(from);
      const bool known = std::any_of(out.streams.begin(), out.streams.end(),
                                     [&](const StreamInfo& s) { return s.uid == info.uid; });
      if (!known) out.streams.push_back(std::move(info));
    } catch (const Error& e) {
      const std::string what = e.what();
      if (out.notes.size() < 100) out.notes.push_back(what.rfind(origin, 0) == 0 ? what : origin + ": " + what);
    }
  }
  return out;
}

}  // namespace metrack::lsl
