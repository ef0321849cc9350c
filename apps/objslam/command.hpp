#pragma once
// Sub-commands of the `objslam` program register themselves: each lives in
// its own apps/objslam/cmd_<name>.cpp with
//     static objslam::apps::CommandRegistrar reg("name", "one-line help", &fn);
// where fn is int(int argc, char** argv) with argv[0] == "name".
namespace objslam::apps {

using CommandFn = int (*)(int argc, char** argv);

struct CommandRegistrar {
  CommandRegistrar(const char* name, const char* help, CommandFn fn);
};

}  // namespace objslam::apps
