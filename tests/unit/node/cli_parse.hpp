#pragma once
// Parses `args` (without the program name) into an options object of flight_node's
// (TransitOptions, SafetyOptions): add() to `app`, then parse. Throws CLI::ParseError as the
// programs would exit on. `app` must outlive the options' use (TransitOptions::resolve asks
// its options whether they were given).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace flight_node::test {

template <class Options>
void parseCli(CLI::App& app, Options* options, std::vector<std::string> args) {
  options->add(app);
  args.insert(args.begin(), "prog");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

}  // namespace flight_node::test
