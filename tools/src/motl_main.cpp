// `motl`: the MOTL command-line tool (simulator, replay, inspection).

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"sim", motl::tools::cmd_sim, "render a scene into a recording directory, or live UDP"},
    {"replay", motl::tools::cmd_replay, "send a recording's datagrams to a running motld"},
    {"vlp16-dump", motl::tools::cmd_vlp16_dump, "print the decoded points of a VLP-16 pcap as CSV"},
    {"run", motl::tools::cmd_run, "run the learning loop on a recording, as fast as possible"},
    {"eval", motl::tools::cmd_eval, "online learning vs an offline baseline: AP per iteration"},
    {"train-legs", motl::tools::cmd_train_legs, "train the 2D leg detector's classifier on simulated recordings"},
    {"train-upper-body", motl::tools::cmd_train_upper_body,
     "build the RGB-D upper-body detector's template from simulated depth"},
    {"view", motl::tools::cmd_view, "the live view's page for an offline run, to scrub through in a browser"},
    {"bag", motl::tools::cmd_bag, "ROS1 bags: list, import into a recording directory, export one"},
    {"annotate", motl::tools::cmd_annotate, "frames to annotate by hand, or annotations from a simulation's truth"},
    {"bench", motl::tools::cmd_bench, "benchmark one pipeline stage on simulated revolutions"},
};

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: motl COMMAND [ARGS...]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  std::fprintf(out, "\n'motl COMMAND --help' describes a command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (name == c.name) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "motl %s: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "motl: unknown command '%s'\n\n", name.c_str());
  print_usage(stderr);
  return 2;
}
