// metrack lsl list: the Lab Streaming Layer streams that answer on the network scope.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "app/cli/lsl_options.h"
#include "io/lsl/resolver.h"

namespace metrack::app {

void add_lsl_network_options(CLI::App* cmd, lsl::NetworkOptions& network) {
  cmd->add_option_function<std::string>(
         "--lsl-scope",
         [&network](const std::string& s) { network.scope = lsl::parse_scope(s, "--lsl-scope"); },
         "How far LSL discovery reaches: machine (this computer only), link (the local network: "
         "broadcast and multicast with TTL 1) or site (multicast with TTL 24)")
      ->check(CLI::IsMember({"machine", "link", "site"}))
      ->default_str("machine");
  cmd->add_option("--lsl-address", network.listen_address,
                  "IPv4 address of the interface to serve and resolve on (default: 127.0.0.1 for "
                  "machine scope, every interface otherwise)")
      ->check(CLI::ValidIPV4);
}

void add_lsl(CLI::App& app, Commands& run) {
  auto* lsl = app.add_subcommand("lsl", "Lab Streaming Layer: the streams on the network");
  lsl->require_subcommand(1);
  struct ListOptions {
    double timeout_s = 1.0;
    lsl::NetworkOptions network;
  };
  const auto opt = std::make_shared<ListOptions>();
  auto* list = lsl->add_subcommand("list", "Streams that answer an LSL query: name, type, channels, rate, host, source_id");
  list->add_option("--timeout", opt->timeout_s, "Seconds to wait for answers")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  add_lsl_network_options(list, opt->network);

  run.add(list, [opt]() -> Outcome {
    const lsl::Resolved found = lsl::resolve(lsl::query_for("", ""), opt->network, opt->timeout_s);
    for (const std::string& note : found.notes) std::fprintf(stderr, "metrack: %s\n", note.c_str());
    std::printf("name\ttype\tchannels\trate_hz\thost\tsource_id\n");
    for (const lsl::StreamInfo& s : found.streams)
      std::printf("%s\t%s\t%d\t%g\t%s\t%s\n", s.name.c_str(), s.type.c_str(), s.channel_count,
                  s.nominal_srate_hz, s.hostname.c_str(), s.source_id.c_str());
    std::fprintf(stderr, "%zu stream(s) answered within %g s (scope %s)\n", found.streams.size(),
                 opt->timeout_s, lsl::scope_name(opt->network.scope));
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
