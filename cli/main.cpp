// lightcast: the command line. `lightcast vertex-colors scene.json [-o out.json]`.
// Same code path as the server: api parses, core shades, api encodes.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <variant>

#include "api/requests.h"
#include "cli/output_file.h"
#include "core/limits.h"

namespace {

constexpr const char* kUsage =
    "usage: lightcast <command> [options]\n"
    "\n"
    "commands:\n"
    "  vertex-colors SCENE.json [-o OUT.json]   light every vertex; the per-vertex colours answer\n"
    "                                           of API.md (stdout without -o)\n"
    "  --help                                   this text\n"
    "  --version                                the version\n"
    "\n"
    "SCENE may be - for standard input. On a bad scene lightcast prints the error (with the JSON\n"
    "Pointer of the field) on stderr, exits 1 and writes no output file.\n";

bool read_input(const std::string& path, std::string& body, std::string& error) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    body = ss.str();
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  body = ss.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "--version") {
    std::cout << "lightcast " << LIGHTCAST_VERSION << "\n";
    return 0;
  }
  if (command != "vertex-colors") {
    std::cerr << "lightcast: unknown command '" << command << "'\n" << kUsage;
    return 2;
  }
  std::string input, output;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "-o" || arg == "--output") && i + 1 < argc) {
      output = argv[++i];
    } else if (input.empty() && (arg == "-" || arg.empty() || arg[0] != '-')) {
      input = arg;
    } else {
      std::cerr << "lightcast: unexpected argument '" << arg << "'\n" << kUsage;
      return 2;
    }
  }
  if (input.empty()) {
    std::cerr << "lightcast: vertex-colors needs a scene file\n" << kUsage;
    return 2;
  }
  std::string body, error;
  if (!read_input(input, body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  const lightcast::api::Answer result =
      lightcast::api::vertex_colors_request(body, lightcast::Limits{});
  if (!result.ok()) {
    const auto& e = result.error;
    std::cerr << "lightcast: " << (e.path.empty() ? "" : e.path + ": ") << e.message << "\n"
              << result.body << "\n";
    return 1;
  }
  if (output.empty()) {
    std::cout << result.body << "\n";
    return std::cout.good() ? 0 : 1;
  }
  if (!lightcast::cli::write_file_atomically(output, result.body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  return 0;
}
