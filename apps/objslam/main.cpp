// objslam: the desktop program. Sub-commands register themselves (see
// command.hpp); this file only dispatches.
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "command.hpp"

namespace objslam::apps {
namespace {
struct Entry {
  const char* help;
  CommandFn fn;
};
std::map<std::string, Entry>& registry() {
  static std::map<std::string, Entry> r;  // ordered: help lists are stable
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, const char* help, CommandFn fn) {
  registry()[name] = Entry{help, fn};
}
}  // namespace objslam::apps

static void usage() {
  std::printf("usage: objslam <command> [options]   (objslam <command> --help for its options)\n\ncommands:\n");
  for (const auto& [name, e] : objslam::apps::registry()) std::printf("  %-10s %s\n", name.c_str(), e.help);
}

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  auto it = objslam::apps::registry().find(argv[1]);
  if (it == objslam::apps::registry().end()) {
    std::fprintf(stderr, "objslam: unknown command '%s'\n", argv[1]);
    usage();
    return 2;
  }
  return it->second.fn(argc - 1, argv + 1);
}
