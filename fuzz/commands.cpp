// The command table of tools/main.cpp as tools/cli.cpp's parse() needs it (names, and the
// [sections] a --config file may give `run`), for the ini harness and the seed writer, which
// link tools/cli.cpp without the commands themselves. Keep the names and run's sections equal
// to tools/main.cpp's.

#include "cli.hpp"

namespace motionkit::cli {
namespace {

int not_linked(const std::vector<std::string>&) {
  throw Error("internal: the fuzz harnesses do not link the commands");
}

}  // namespace

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"import", "", "", not_linked},
      {"info", "", "", not_linked},
      {"generate", "", "", not_linked},
      {"denoise", "", "", not_linked},
      {"segment", "", "", not_linked},
      {"fit", "", "", not_linked},
      {"invariants", "", "", not_linked},
      {"fitts", "", "", not_linked},
      {"run", "", "", not_linked, {"import", "denoise", "segment", "fit", "invariants", "fitts"}},
      {"export", "", "", not_linked},
      {"report", "", "", not_linked},
      {"regenerate", "", "", not_linked},
      {"benchmark-mg", "", "", not_linked},
  };
  return list;
}

}  // namespace motionkit::cli
