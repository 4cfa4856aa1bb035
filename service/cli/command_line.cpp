#include "service/cli/command_line.h"

#include <iostream>

#include "formats/errors.h"

namespace lippmann::cli {

int run_command_line(int argc, char** argv, const std::string& description,
                     const std::function<void(CLI::App&)>& add_commands) try {
  CLI::App app{description};
  app.require_subcommand(1);
  add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (argc > 1 && argv[1][0] != '-' &&
        app.get_subcommands([&](const CLI::App* c) { return c->check_name(argv[1]); }).empty()) {
      std::cerr << "lippmann: unknown command '" << argv[1] << "'; run with --help for the list\n";
      return 2;
    }
    const int code = app.exit(e);  // prints help (code 0) or the usage error
    return code == 0 ? 0 : 2;
  } catch (const formats::InputError& e) {
    std::cerr << "lippmann: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lippmann: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  // Setting up the commands, or a handler above, failed: a message and 1, not std::terminate.
  std::cerr << "lippmann: failed: " << e.what() << "\n";
  return 1;
}

}  // namespace lippmann::cli
