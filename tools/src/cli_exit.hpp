#pragma once
// The exit of a `motl` command whose arguments did not parse (CLI11): --help prints and exits 0;
// a bad command line prints the error and the hint and exits 2, as every `motl` command does.

#include <CLI/CLI.hpp>

namespace motl::tools {

inline int cli_exit(const CLI::App& app, const CLI::ParseError& e) { return app.exit(e) == 0 ? 0 : 2; }

}  // namespace motl::tools
