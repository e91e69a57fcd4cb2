// Commands of the contract (../shared/design/CLI.md) whose algorithms land in later issues. They
// take their documented arguments so scripts and --help work today, then say so and exit 2.
// Each moves to a file of its own when its issue lands.

#include <vector>

#include "common.h"

namespace scanfit::cli {
namespace {

struct Argument {
  const char* name;
  const char* help;
  bool required;
};

struct LaterCommand {
  const char* name;
  const char* help;
  const char* issue;
  std::vector<Argument> positionals;
  std::vector<Argument> options;  // all taken as text until the command is implemented
};

const std::vector<LaterCommand>& later_commands() {
  static const std::vector<LaterCommand> commands = {
      {"reconstruct", "Partition-of-unity implicit reconstruction, polygonized.", "a later issue (reconstruction)",
       {{"IN", "scan", true}, {"OUT", "mesh output", true}},
       {{"--surfaces", "surfaces.json to use", false}, {"--tolerance", "model units or 1x", false}}},
  };
  return commands;
}

}  // namespace

void add_later_commands(CLI::App& root) {
  for (const LaterCommand& spec : later_commands()) {
    auto common = std::make_shared<CommonOptions>();
    auto values = std::make_shared<std::vector<std::string>>(spec.positionals.size() + spec.options.size());
    CLI::App* command = root.add_subcommand(spec.name, std::string(spec.help) + "\nNot implemented yet: comes with " +
                                                           spec.issue + ".");
    std::size_t slot = 0;
    for (const Argument& a : spec.positionals) {
      CLI::Option* option = command->add_option(a.name, (*values)[slot++], a.help);
      if (a.required) option->required();
    }
    for (const Argument& a : spec.options) command->add_option(a.name, (*values)[slot++], a.help);
    add_common_options(*command, *common);
    // The callback owns the option storage, which must live as long as the parser.
    command->callback([name = std::string(spec.name), issue = std::string(spec.issue), values, common] {
      throw NotImplemented(name + ": not implemented yet; it comes with " + issue);
    });
  }
}

}  // namespace scanfit::cli
