#pragma once
// Parses `args` (without the program name) into an options object of flight_node's
// (TransitOptions, SafetyOptions): add() to a fresh CLI::App, then parse. Throws
// CLI::ParseError as the programs would exit on.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace flight_node::test {

template <class Options>
void parseCli(Options* options, std::vector<std::string> args) {
  CLI::App app;
  options->add(app);
  args.insert(args.begin(), "prog");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

}  // namespace flight_node::test
